// A GL context with no display (EGL surfaceless), offscreen framebuffers and PNG output.
// EGL is called directly (libEGL): epoxy's EGL dispatch cannot work before a display exists.
// GL calls go through epoxy, which finds the EGL context by itself.
#include <anemone/render.hpp>

// epoxy's GL header must come before EGL's (both define the Khronos types).
#include <epoxy/gl.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <stb_image_write.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "../io/replace_file.hpp"

namespace anemone::render {

struct OffscreenContext::Impl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
};

OffscreenContext::OffscreenContext() : impl_(std::make_unique<Impl>()) {
    Impl& d = *impl_;
    d.display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d.display == EGL_NO_DISPLAY || !eglInitialize(d.display, nullptr, nullptr)) {
        throw std::runtime_error(
            fmt::format("no EGL surfaceless display (EGL error 0x{:x}); install Mesa's EGL driver "
                        "(Debian: libegl-mesa0 libgl1-mesa-dri)",
                        unsigned(eglGetError())));
    }
    const EGLint configAttributes[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                                       EGL_ALPHA_SIZE, 8, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                       // surfaceless configs offer pbuffers, not windows
                                       EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(d.display, configAttributes, &config, 1, &count) || count < 1 ||
        !eglBindAPI(EGL_OPENGL_API)) {
        eglTerminate(d.display);
        throw std::runtime_error("EGL offers no RGBA8 OpenGL configuration");
    }
    const EGLint contextAttributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                        4,
                                        EGL_CONTEXT_MINOR_VERSION,
                                        5,
                                        EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                        EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                        EGL_NONE};
    d.context = eglCreateContext(d.display, config, EGL_NO_CONTEXT, contextAttributes);
    if (d.context == EGL_NO_CONTEXT ||
        !eglMakeCurrent(d.display, EGL_NO_SURFACE, EGL_NO_SURFACE, d.context)) {
        eglTerminate(d.display);
        throw std::runtime_error(
            fmt::format("cannot create an OpenGL 4.5 core context (EGL error 0x{:x})",
                        unsigned(eglGetError())));
    }
}

OffscreenContext::~OffscreenContext() {
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(impl_->display, impl_->context);
    eglTerminate(impl_->display);
}

std::string OffscreenContext::description() const {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return fmt::format("{}, OpenGL {}", renderer ? renderer : "?", version ? version : "?");
}

Framebuffer::Framebuffer(int width, int height, int samples)
    : width_(width), height_(height), samples_(std::max(samples, 1)) {
    if (width < 1 || height < 1 || width > 16384 || height > 16384) {
        throw std::invalid_argument(fmt::format(
            "a framebuffer of {}x{} pixels; each side must be 1 to 16384", width, height));
    }
    GLint maxSide = 0, maxSamples = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSide);
    glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
    if (width > maxSide || height > maxSide || samples_ > std::max(maxSamples, 1)) {
        throw std::invalid_argument(
            fmt::format("the GL driver makes framebuffers of at most {}x{} pixels and {} samples",
                        maxSide, maxSide, maxSamples));
    }
    glCreateRenderbuffers(1, &colour_);
    glCreateRenderbuffers(1, &depth_);
    glNamedRenderbufferStorageMultisample(colour_, samples_ > 1 ? samples_ : 0, GL_RGBA8, width,
                                          height);
    glNamedRenderbufferStorageMultisample(depth_, samples_ > 1 ? samples_ : 0, GL_DEPTH_COMPONENT24,
                                          width, height);
    if (glGetError() == GL_OUT_OF_MEMORY) {
        throw std::invalid_argument(
            fmt::format("the GL driver has no memory for a {}x{} framebuffer with {} samples",
                        width, height, samples_));
    }
    glCreateFramebuffers(1, &drawFbo_);
    glNamedFramebufferRenderbuffer(drawFbo_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
    glNamedFramebufferRenderbuffer(drawFbo_, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
    glCreateRenderbuffers(1, &resolveColour_);
    glNamedRenderbufferStorage(resolveColour_, GL_RGBA8, width, height);
    glCreateFramebuffers(1, &resolveFbo_);
    glNamedFramebufferRenderbuffer(resolveFbo_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                   resolveColour_);
    if (glCheckNamedFramebufferStatus(drawFbo_, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE ||
        glCheckNamedFramebufferStatus(resolveFbo_, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error(
            fmt::format("the GL driver cannot make a {}x{} framebuffer with {} samples", width,
                        height, samples_));
    }
}

Framebuffer::~Framebuffer() {
    glDeleteFramebuffers(1, &drawFbo_);
    glDeleteFramebuffers(1, &resolveFbo_);
    glDeleteRenderbuffers(1, &colour_);
    glDeleteRenderbuffers(1, &depth_);
    glDeleteRenderbuffers(1, &resolveColour_);
}

void Framebuffer::bind() {
    glBindFramebuffer(GL_FRAMEBUFFER, drawFbo_);
    glViewport(0, 0, width_, height_);
}

Image Framebuffer::read() {
    glBlitNamedFramebuffer(drawFbo_, resolveFbo_, 0, 0, width_, height_, 0, 0, width_, height_,
                           GL_COLOR_BUFFER_BIT, GL_NEAREST);
    Image image;
    image.width = width_;
    image.height = height_;
    image.rgba.resize(std::size_t(width_) * std::size_t(height_) * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFbo_);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    // GL's rows run bottom-up; images run top-down.
    const std::size_t row = std::size_t(width_) * 4;
    std::vector<std::uint8_t> swap(row);
    for (int y = 0; y < height_ / 2; ++y) {
        std::uint8_t* a = image.rgba.data() + std::size_t(y) * row;
        std::uint8_t* b = image.rgba.data() + std::size_t(height_ - 1 - y) * row;
        std::memcpy(swap.data(), a, row);
        std::memcpy(a, b, row);
        std::memcpy(b, swap.data(), row);
    }
    return image;
}

bool writePng(const Image& image, const std::filesystem::path& path, std::string& error) {
    std::vector<std::uint8_t> bytes;
    const auto append = [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<std::uint8_t>*>(context);
        const auto* p = static_cast<const std::uint8_t*>(data);
        out->insert(out->end(), p, p + size);
    };
    if (image.width < 1 || image.height < 1 ||
        !stbi_write_png_to_func(append, &bytes, image.width, image.height, 4, image.rgba.data(),
                                image.width * 4)) {
        error = "the PNG encoder failed";
        return false;
    }
    return detail::writeFileAtomically(path, bytes.data(), bytes.size(), "", error);
}

}  // namespace anemone::render
