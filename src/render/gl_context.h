// An off-screen OpenGL context without a display: OSMesa (Mesa's llvmpipe software renderer
// on Debian). The context is made current on the calling thread; every GL call (MuJoCo's mjr_*)
// must happen on that thread. MuJoCo renders into its own off-screen framebuffer object, so
// the OSMesa buffer itself stays tiny.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/render_options.h"

namespace carbench::render {

class OsMesaContext {
 public:
  // Throws core::ConfigError when OSMesa cannot create or bind a context.
  OsMesaContext();
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  // Binds the context to the calling thread (again).
  void makeCurrent();
  // GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string renderer() const;
  // GL_MAX_RENDERBUFFER_SIZE: the largest off-screen buffer side.
  int maxRenderbufferSize() const;
  // Reads the currently bound read framebuffer as RGBA (bottom row first); faster than RGB in
  // llvmpipe (no per-pixel repacking).
  void readRgba(int width, int height, unsigned char* out) const;
  // Sampling of a 2D texture (no anisotropic filtering in any mode).
  void setTextureFilter(unsigned texture, TextureFilter filter);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace carbench::render
