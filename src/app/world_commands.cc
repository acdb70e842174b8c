// carbench world corridor|clutter|barn: write a generated world as an MJCF file.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "app/cli.h"
#include "core/error.h"
#include "core/files.h"
#include "core/params.h"
#include "sim/world_gen.h"

namespace carbench::app {

void addWorldCommands(CLI::App& app) {
  struct Options {
    std::string kind;
    std::int64_t seed = 1;
    std::string out;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("world", "Write a generated world (corridor, clutter, or BARN world N) as an MJCF file");
  cmd->add_option("kind", o->kind, "corridor | clutter | barn")->required()->check(CLI::IsMember({"corridor", "clutter", "barn"}));
  cmd->add_option("--seed", o->seed, "seed of the generator (barn: the world number)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", o->out, "output file (default: standard output)");
  cmd->add_option("--set", o->sets, "override a generator parameter, e.g. --set corridor_width_m=0.8 (keys: `carbench params`, world.generator.*)");
  commands().push_back({cmd, [o] {
    core::Json j = core::Json::object();
    for (const auto& s : o->sets) core::applyOverride(j, s);
    const auto params = core::readParams<sim::WorldGenParams>(&j, "--set", "world.generator.");
    const auto w = sim::generateWorld(fmt::format("{}:{}", o->kind, o->seed), params, "carbench world");
    if (o->out.empty()) {
      std::fwrite(w.mjcf.data(), 1, w.mjcf.size(), stdout);
    } else {
      prepareOutputFile(o->out);
      core::writeFileAtomic(o->out, w.mjcf);
      fmt::print("{}: {}:{} start ({:.2f}, {:.2f}, {:.2f}) goal ({:.2f}, {:.2f}, {:.2f})\n", o->out, o->kind, o->seed, w.start.x,
                 w.start.y, w.start.yaw, w.goal.x, w.goal.y, w.goal.yaw);
    }
    return 0;
  }});
}

}  // namespace carbench::app
