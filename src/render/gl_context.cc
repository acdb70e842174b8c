#include "render/gl_context.h"

#include <GL/osmesa.h>

#include <fmt/format.h>

#include "core/error.h"

namespace carbench::render {
namespace {

constexpr int kBufferSide = 16;  // the default framebuffer is unused: MuJoCo renders to its FBO

using GetStringFn = const GLubyte* (*)(GLenum);
using GetIntegervFn = void (*)(GLenum, GLint*);
using ReadPixelsFn = void (*)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void*);
using PixelStoreiFn = void (*)(GLenum, GLint);
using BindTextureFn = void (*)(GLenum, GLuint);
using TexParameteriFn = void (*)(GLenum, GLenum, GLint);
using TexParameterfFn = void (*)(GLenum, GLenum, GLfloat);
constexpr GLenum kMaxAnisotropy = 0x84FE;  // GL_TEXTURE_MAX_ANISOTROPY (EXT_texture_filter_anisotropic)

template <class F>
F glFunction(const char* name) {
  auto f = reinterpret_cast<F>(OSMesaGetProcAddress(name));
  if (f == nullptr) throw core::ConfigError(fmt::format("OSMesa: OpenGL function {} is not available", name));
  return f;
}

}  // namespace

struct OsMesaContext::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer = std::vector<unsigned char>(kBufferSide * kBufferSide * 4);
  GetStringFn get_string = nullptr;
  GetIntegervFn get_integerv = nullptr;
  ReadPixelsFn read_pixels = nullptr;
  PixelStoreiFn pixel_storei = nullptr;
  BindTextureFn bind_texture = nullptr;
  TexParameteriFn tex_parameteri = nullptr;
  TexParameterfFn tex_parameterf = nullptr;
};

OsMesaContext::OsMesaContext() : impl_(std::make_unique<Impl>()) {
  impl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (impl_->ctx == nullptr) {
    throw core::ConfigError("OSMesa: cannot create an off-screen OpenGL context (is libosmesa6 installed?)");
  }
  makeCurrent();
  impl_->get_string = glFunction<GetStringFn>("glGetString");
  impl_->get_integerv = glFunction<GetIntegervFn>("glGetIntegerv");
  impl_->read_pixels = glFunction<ReadPixelsFn>("glReadPixels");
  impl_->pixel_storei = glFunction<PixelStoreiFn>("glPixelStorei");
  impl_->bind_texture = glFunction<BindTextureFn>("glBindTexture");
  impl_->tex_parameteri = glFunction<TexParameteriFn>("glTexParameteri");
  impl_->tex_parameterf = glFunction<TexParameterfFn>("glTexParameterf");
}

OsMesaContext::~OsMesaContext() {
  if (!impl_ || impl_->ctx == nullptr) return;
  // Unbind first: a context destroyed while current keeps its framebuffer referenced.
  if (OSMesaGetCurrentContext() == impl_->ctx) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(impl_->ctx);
}

void OsMesaContext::makeCurrent() {
  if (OSMesaGetCurrentContext() == impl_->ctx) return;
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, kBufferSide, kBufferSide)) {
    throw core::ConfigError("OSMesa: cannot make the off-screen OpenGL context current");
  }
}

std::string OsMesaContext::renderer() const {
  const GLubyte* s = impl_->get_string(GL_RENDERER);
  return s == nullptr ? std::string("unknown") : std::string(reinterpret_cast<const char*>(s));
}

int OsMesaContext::maxRenderbufferSize() const {
  GLint v = 0;
  impl_->get_integerv(GL_MAX_RENDERBUFFER_SIZE, &v);
  return v;
}

void OsMesaContext::readRgba(int width, int height, unsigned char* out) const {
  impl_->pixel_storei(GL_PACK_ALIGNMENT, 4);
  impl_->read_pixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, out);
}

void OsMesaContext::setTextureFilter(unsigned texture, TextureFilter filter) {
  impl_->bind_texture(GL_TEXTURE_2D, texture);
  impl_->tex_parameterf(GL_TEXTURE_2D, kMaxAnisotropy, 1.0f);
  switch (filter) {
    case TextureFilter::kNearest:
      impl_->tex_parameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
      impl_->tex_parameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      break;
    case TextureFilter::kBilinear:
      impl_->tex_parameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
      impl_->tex_parameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      break;
    case TextureFilter::kTrilinear:
      impl_->tex_parameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      impl_->tex_parameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      break;
  }
  impl_->bind_texture(GL_TEXTURE_2D, 0);
}

}  // namespace carbench::render
