#include "sim/car_params.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"

namespace carbench::sim {
namespace {

// MJCF numbers: short, exact enough and locale-independent, so the golden file is stable.
std::string n(double v) {
  if (v == 0.0) return "0";
  return fmt::format("{:.6g}", v);
}

// ROS roll-pitch-yaw (fixed axes X, Y, Z) as an MJCF quaternion "w x y z".
std::string rpyQuat(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll / 2), sr = std::sin(roll / 2);
  const double cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  const double w = cr * cp * cy + sr * sp * sy;
  const double x = sr * cp * cy - cr * sp * sy;
  const double y = cr * sp * cy + sr * cp * sy;
  const double z = cr * cp * sy - sr * sp * cy;
  return fmt::format("{} {} {} {}", n(w), n(x), n(y), n(z));
}

std::string site(const char* name, const MountParams& m, const char* rgba) {
  return fmt::format(R"(      <site name="{}" pos="{} {} {}" quat="{}" size="0.008" rgba="{}" group="1"/>
)",
                     name, n(m.x_m), n(m.y_m), n(m.z_m), rpyQuat(m.roll_rad, m.pitch_rad, m.yaw_rad), rgba);
}

std::string wheel(const std::string& name, double x, double y, double radius, const CarParams& car) {
  const auto& g = car.geometry;
  const auto& t = car.tyre;
  std::string shape;
  if (g.wheel_shape == "sphere") {
    shape = fmt::format(R"(type="sphere" size="{}")", n(radius));
  } else {
    shape = fmt::format(R"(type="cylinder" size="{} {}" quat="0.707107 0.707107 0 0")", n(radius), n(g.wheel_width_m / 2));
  }
  return fmt::format(R"(      <body name="wheel_{0}" pos="{12} {1} 0">
        <joint name="wheel_{0}" type="hinge" axis="0 1 0" damping="{2}" armature="{11}"/>
        <geom name="wheel_{0}" {3} mass="{4}" rgba="0.1 0.1 0.1 1" group="1"
              condim="{5}" friction="{6} {7} {8}" priority="1" solmix="1000" solref="{9} {10}"/>
      </body>
)",
                     name, n(y), n(car.motor.joint_damping), shape, n(car.mass.wheel_kg), t.condim, n(t.mu),
                     n(t.torsional_m), n(t.rolling_m), n(-t.stiffness), n(-t.damping), n(car.motor.armature_kgm2), n(x));
}

// The drive wheels: one per side on the axle (differential), or a front wheel "wheel_SIDE" (the
// one the side's motor and encoder sit on) and a rear wheel "wheel_SIDE_rear" per side.
std::string wheels(const CarParams& car) {
  const double half_track = car.trueTrack() / 2;
  if (!car.skidSteer()) {
    return wheel("left", 0.0, half_track, car.trueLeftRadius(), car) +
           wheel("right", 0.0, -half_track, car.trueRightRadius(), car);
  }
  const double half_base = car.geometry.wheelbase_m / 2;
  return wheel("left", half_base, half_track, car.trueLeftRadius(), car) +
         wheel("left_rear", -half_base, half_track, car.trueLeftRadius(), car) +
         wheel("right", half_base, -half_track, car.trueRightRadius(), car) +
         wheel("right_rear", -half_base, -half_track, car.trueRightRadius(), car);
}

// The skid steer's drive train, one motor per side as the Jackal's: the motor's torque goes to
// both wheels of its side through a fixed tendon (half each), and each rear wheel turns with its
// side's front wheel (the gears between motor and wheels), a stiff equality constraint (time
// constant two 1 ms physics steps; MuJoCo raises it to 2 steps at longer steps). The side's
// encoder reads the front wheel's joint, which is the motor's angle.
std::string couplings(const CarParams& car) {
  if (!car.skidSteer()) return "";
  return R"(  <tendon>
    <fixed name="drive_left"><joint joint="wheel_left" coef="0.5"/><joint joint="wheel_left_rear" coef="0.5"/></fixed>
    <fixed name="drive_right"><joint joint="wheel_right" coef="0.5"/><joint joint="wheel_right_rear" coef="0.5"/></fixed>
  </tendon>
  <equality>
    <joint name="coupling_left" joint1="wheel_left_rear" joint2="wheel_left" polycoef="0 1 0 0 0" solref="0.002 1" solimp="0.95 0.99 0.001"/>
    <joint name="coupling_right" joint1="wheel_right_rear" joint2="wheel_right" polycoef="0 1 0 0 0" solref="0.002 1" solimp="0.95 0.99 0.001"/>
  </equality>
)";
}

// The chassis box (and the casters of a differential car). With an explicit inertia the body
// gets an <inertial> at the centre of mass, which MuJoCo then uses instead of the geoms' masses.
std::string chassis(const CarParams& car) {
  const auto& g = car.geometry;
  const auto& mass = car.mass;
  const double r = g.wheel_radius_m;
  const double chassis_z = g.ground_clearance_m - r + g.chassis_height_m / 2;
  std::string xml;
  const bool own_inertia = mass.explicitInertia();
  if (own_inertia) {
    xml += fmt::format(R"(      <inertial pos="{} 0 {}" mass="{}" diaginertia="{} {} {}"/>
)",
                       n(mass.com_offset_x_m), n(chassis_z + mass.com_offset_z_m), n(mass.chassis_kg),
                       n(mass.chassis_ixx_kgm2), n(mass.chassis_iyy_kgm2), n(mass.chassis_izz_kgm2));
  }
  xml += fmt::format(R"(      <geom name="chassis" type="box" size="{} {} {}" pos="{} 0 {}" mass="{}" rgba="0.2 0.45 0.8 1" group="1"/>
)",
                     n(g.chassis_length_m / 2), n(g.chassis_width_m / 2), n(g.chassis_height_m / 2),
                     n(own_inertia ? 0.0 : mass.com_offset_x_m), n(chassis_z), n(mass.chassis_kg));
  if (car.skidSteer()) return xml;
  const double caster_z = g.caster_radius_m - r;
  for (const double x : {g.caster_offset_m, -g.caster_offset_m}) {
    xml += fmt::format(R"(      <geom name="caster_{}" type="sphere" size="{}" pos="{} 0 {}" mass="{}" condim="1" priority="4" friction="0 0 0" rgba="0.6 0.6 0.6 1" group="1"/>
)",
                       x > 0 ? "front" : "rear", n(g.caster_radius_m), n(x), n(caster_z), n(mass.caster_kg));
  }
  return xml;
}

// A torque motor: carbench's MotorModel sets its torque (N m) every physics step.
std::string motor(const char* side, const CarParams& car) {
  const double t = car.motor.max_torque_nm;
  if (car.skidSteer()) {
    return fmt::format(R"(    <motor name="motor_{0}" tendon="drive_{0}" ctrlrange="{1} {2}"/>
)",
                       side, n(-t), n(t));
  }
  return fmt::format(R"(    <motor name="motor_{0}" joint="wheel_{0}" ctrlrange="{1} {2}"/>
)",
                     side, n(-t), n(t));
}

}  // namespace

double CarParams::totalMassKg() const {
  if (skidSteer()) return mass.chassis_kg + 4 * mass.wheel_kg;
  return mass.chassis_kg + 2 * mass.wheel_kg + (mass.explicitInertia() ? 0.0 : 2 * mass.caster_kg);
}

void CarParams::validate(const std::string& source) const {
  const auto& g = geometry;
  auto fail = [&](const std::string& what) { throw core::ConfigError(fmt::format("{}: car: {}", source, what)); };
  if (!skidSteer() && g.caster_radius_m > g.wheel_radius_m) {
    fail(fmt::format("geometry.caster_radius_m = {} must not exceed geometry.wheel_radius_m = {}", g.caster_radius_m,
                     g.wheel_radius_m));
  }
  if (skidSteer() && g.wheelbase_m <= 2 * g.wheel_radius_m) {
    fail(fmt::format("geometry.wheelbase_m = {} must exceed the wheel diameter {} (the front and rear wheels would overlap)",
                     g.wheelbase_m, 2 * g.wheel_radius_m));
  }
  if (skidSteer() && !urdf.empty()) {
    fail("geometry.drive = skid_steer builds carbench's own four-wheel car; a URDF car (car.urdf) drives its two joints urdf_left_joint and urdf_right_joint: leave geometry.drive differential");
  }
  if (g.ground_clearance_m >= 2 * g.wheel_radius_m) {
    fail(fmt::format("geometry.ground_clearance_m = {} must be below the wheel diameter {}", g.ground_clearance_m,
                     2 * g.wheel_radius_m));
  }
  if (trueTrack() <= 2 * g.wheel_width_m) fail("track_m (+ calibration.track_error_m) is narrower than two wheels");
}

std::string generateCarMjcf(const CarParams& car, const SensorMounts& mounts) {
  std::string xml;
  xml += "<!-- Generated by carbench from CarParams (src/sim/car_params.h); `carbench model` regenerates it.\n"
         "     Units SI, angles radians. Body frame base_link = middle of the drive axle, x forward, z up. -->\n";
  xml += fmt::format(R"(<mujoco model="{}">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
)",
                     car.skidSteer() ? "skidsteer" : "diffcar");
  xml += fmt::format(R"(    <body name="base_link" pos="0 0 {}">
      <freejoint name="root"/>
)",
                     n(car.geometry.wheel_radius_m));
  xml += chassis(car);
  xml += site("lidar", mounts.lidar, "0.9 0.2 0.2 1");
  xml += site("imu", mounts.imu, "0.2 0.9 0.2 1");
  xml += site("jp61", mounts.jp61, "0.9 0.9 0.2 1");
  xml += wheels(car);
  xml += R"(    </body>
  </worldbody>
)";
  xml += couplings(car);
  xml += "  <actuator>\n";
  xml += motor("left", car);
  xml += motor("right", car);
  xml += "  </actuator>\n";
  xml += kCarSensorsMjcf;
  xml += "</mujoco>\n";
  return xml;
}

}  // namespace carbench::sim
