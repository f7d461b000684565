#include "view_common.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace anemone::cli {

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
                std::sscanf(text.c_str(), "%dx%d", &size.width, &size.height);
            },
            fmt::format("Image size WxH in pixels (default {}x{})", size.width, size.height))
        ->check([](const std::string& text) -> std::string {
            int w = 0, h = 0;
            char tail = 0;
            if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2)
                return "expected WxH, e.g. 1280x720";
            if (w < 16 || h < 16 || w > 8192 || h > 8192)
                return "each side must be 16 to 8192 pixels";
            return "";
        });
}

}  // namespace anemone::cli
