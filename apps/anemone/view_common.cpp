#include "view_common.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>

namespace anemone::cli {
namespace {

/// "WxH", each side a whole number of 16 to 8192 pixels, nothing else (no wrap-around:
/// 4294967312x16 is refused, not read as 16x16).
std::optional<ImageSize> parseSize(const std::string& text) {
    const auto x = text.find('x');
    if (x == std::string::npos) return std::nullopt;
    ImageSize size;
    const char* begin = text.data();
    const auto [w, we] = std::from_chars(begin, begin + x, size.width);
    const auto [h, he] = std::from_chars(begin + x + 1, begin + text.size(), size.height);
    if (we != std::errc() || he != std::errc() || w != begin + x || h != begin + text.size())
        return std::nullopt;
    if (size.width < 16 || size.height < 16 || size.width > 8192 || size.height > 8192)
        return std::nullopt;
    return size;
}

}  // namespace

void addCameraOption(CLI::App& command, CameraOption& option) {
    command
        .add_option("--camera", option.text,
                    "Camera X,Y,Z:TX,TY,TZ[:FOV] (m, m, degrees), overriding the scene's [camera]")
        ->check([&option](const std::string& text) -> std::string {
            render::Camera c;
            double fov = c.fovDegrees;
            char tail = 0;
            const int read = std::sscanf(text.c_str(), "%lf,%lf,%lf:%lf,%lf,%lf:%lf%c",
                                         &c.position.x, &c.position.y, &c.position.z, &c.target.x,
                                         &c.target.y, &c.target.z, &fov, &tail);
            if (read != 6 && read != 7) {
                return "expected X,Y,Z:TX,TY,TZ or X,Y,Z:TX,TY,TZ:FOV, e.g. 0,-2,1:0,0,0.2:40";
            }
            for (const double v :
                 {c.position.x, c.position.y, c.position.z, c.target.x, c.target.y, c.target.z}) {
                if (!(std::abs(v) <= 1e12))
                    return "each coordinate must be a finite number, at most 1e12 m";
            }
            if (!(fov > 1.0 && fov < 170.0)) return "the field of view must be 1 to 170 degrees";
            if (c.position == c.target) return "the camera cannot look at its own position";
            c.fovDegrees = fov;
            option.camera = c;
            return "";
        });
}

render::Camera cameraAt(const CameraOption& option, const Scene& scene,
                        const render::Camera& framing, double time) {
    if (option.camera) return *option.camera;
    if (!scene.camera) return framing;
    render::Camera c;
    c.position = scene.camera->position.at(time);
    c.target = scene.camera->target.at(time);
    c.fovDegrees = scene.camera->fovDegrees;
    if (c.position == c.target) c.position += Vec3(0, -1e-3, 0);
    return c;
}

void addSizeOption(CLI::App& command, ImageSize& size) {
    command
        .add_option_function<std::string>(
            "--size",
            [&size](const std::string& text) {
                const auto parsed = parseSize(text);
                size = *parsed;
            },
            fmt::format("Image size WxH in pixels (default {}x{})", size.width, size.height))
        ->check([](const std::string& text) -> std::string {
            return parseSize(text) ? ""
                                   : "expected WxH with each side 16 to 8192 pixels, e.g. 1280x720";
        });
}

}  // namespace anemone::cli
