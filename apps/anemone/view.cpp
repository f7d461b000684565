// anemone view SCENE: the real-time viewer (GLFW + Dear ImGui 1.86). Orbit, pan and zoom; play,
// pause, step and scrub; grab a fish or a singularity and drag it; toggle Source and Hole; edit
// the solver, the fluid, the fibers' K and n and every singularity live; save the edited scene.
// For tests and scripts: --screenshot FILE --frames N [--drag NAME:DX,DY,DZ] runs N frames of
// fixed length, drags NAME by the given offset during them through the same code the mouse uses,
// writes the last frame and exits.
#include <anemone/marine_snow.hpp>
#include <anemone/output_file.hpp>
#include <anemone/timeline.hpp>

#include <epoxy/gl.h>
// GLFW after epoxy: epoxy must be the first GL header.
#include <GLFW/glfw3.h>
#include <fmt/format.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>

#include "common.hpp"
#include "view_common.hpp"

namespace anemone::cli {
namespace {

// Specks of marine snow in the viewer, as many as `anemone render --snow` is given in the demo.
constexpr std::size_t kSnowSpecks = 20000;

using Clock = std::chrono::steady_clock;

// A combo box over E's names (anemone/enum_names.hpp): a new enumerator shows up by itself.
template <class E>
bool enumCombo(const char* label, E& value) {
    bool changed = false;
    if (ImGui::BeginCombo(label, std::string(nameOf(value)).c_str())) {
        for (const E candidate : enumerators<E>()) {
            const bool selected = candidate == value;
            if (ImGui::Selectable(std::string(nameOf(candidate)).c_str(), selected) && !selected) {
                value = candidate;
                changed = true;
            }
        }
        ImGui::EndCombo();
    }
    return changed;
}

struct Selection {
    enum class Kind { None, Carrier, Singularity } kind = Kind::None;
    std::size_t index = 0;
    [[nodiscard]] bool any() const { return kind != Kind::None; }
};

struct Options {
    std::string scene, screenshot, drag, save;
    long long frames = 0;
    double fps = 30.0;
    int threads = 0;
    SceneFlags sceneFlags;
    bool hideUi = false;
    ImageSize size;
    CameraOption camera;
};

class Viewer {
public:
    Viewer(const Options& options, Scene scene, std::string sceneText)
        : options_(options), scene_(std::move(scene)), sceneText_(std::move(sceneText)) {
        // Saving next to the scene, not over it: the rewrite drops the original's comments.
        std::filesystem::path save(options.scene);
        save.replace_extension(".edited.toml");
        if (!options.save.empty()) save = options.save;
        std::snprintf(savePath_, sizeof savePath_, "%s", save.string().c_str());
        showUi_ = !options.hideUi;
        findGroups();
    }

    int run();

private:
    // ---- simulation -------------------------------------------------------------------------
    // Fibers by FiberLook::group (a species' tentacles, its feet, seagrass...), each with its
    // own K factor and n, edited in the species panel.
    struct Group {
        std::string name;
        std::size_t fibers = 0;
        double stiffnessScale = 1.0, exponent = -1.0;  // exponent < 0: each fiber's own
        double originalExponent = 2.0;
    };
    void findGroups() {
        for (const FiberDesc& f : scene_.world.fibers) {
            const std::string name = f.look.group.empty() ? "fibers" : f.look.group;
            auto it = std::find_if(groups_.begin(), groups_.end(),
                                   [&](const Group& g) { return g.name == name; });
            if (it == groups_.end()) {
                groups_.push_back({name, 0, 1.0, -1.0, f.exponent});
                it = groups_.end() - 1;
            }
            ++it->fibers;
        }
    }
    Group& groupOf(const FiberDesc& f) {
        const std::string name = f.look.group.empty() ? "fibers" : f.look.group;
        return *std::find_if(groups_.begin(), groups_.end(),
                             [&](const Group& g) { return g.name == name; });
    }
    WorldDesc editedDesc() {
        WorldDesc desc = scene_.world;
        for (FiberDesc& f : desc.fibers) {
            const Group& g = groupOf(f);
            f.stiffness *= stiffnessScale_ * g.stiffnessScale;
            if (g.exponent > 0.0) f.exponent = g.exponent;
        }
        return desc;
    }
    // A new world from the edited description. It goes on from the old world's motion now (an
    // edit applies from the current time on), or is simulated from t = 0 up to `time` when there
    // is no old world.
    void rebuild(double time) {
        auto world = std::make_unique<World>(editedDesc());
        if (world_) {
            world->restoreState(world_->saveState());  // the same fibers: always accepted
            timeline_.dropAfter(world_->time());
        }
        world_ = std::move(world);
        renderer_ = std::make_unique<render::Renderer>(*world_, render::RendererSettings{});
        renderer_->capture(*world_);
        timeline_.record(*world_);
        advance(time);
    }
    // Scrubbing: backwards from the nearest saved state before `time`, forwards by stepping on.
    void seek(double time) {
        if (time + 1e-6 < world_->time() - world_->settings().solver.timeStep &&
            timeline_.restoreBefore(*world_, time)) {
            renderer_->capture(*world_);
        }
        advance(time);
    }
    void advance(double time) {
        time_ = std::max(time, 0.0);
        const double dt = world_->settings().solver.timeStep;
        FrameClock clock(dt);
        blend_ = clock.advance(
            *world_, time_,
            [&] {
                const auto start = Clock::now();
                world_->step(dt);
                const double ms =
                    std::chrono::duration<double, std::milli>(Clock::now() - start).count();
                msPerStep_ = msPerStep_ > 0.0 ? 0.9 * msPerStep_ + 0.1 * ms : ms;
                timeline_.record(*world_);
            },
            [&] { renderer_->capture(*world_); });
    }
    void fieldEdited() { world_->field() = scene_.world.field; }

    // ---- objects ----------------------------------------------------------------------------
    Vec3 positionOf(Selection s) const {
        const FlowField& field = scene_.world.field;
        if (s.kind == Selection::Kind::Carrier) return field.carrierPose(s.index, time_).position;
        return field.centerAt(s.index, time_);
    }
    // Moves a carrier's whole path, or a free singularity's centre track, by delta; a singularity
    // riding a carrier moves its carrier.
    void moveObject(Selection s, Vec3 delta) {
        FlowField& field = scene_.world.field;
        if (s.kind == Selection::Kind::Singularity && field.singularities[s.index].carrier >= 0) {
            s = {Selection::Kind::Carrier, std::size_t(field.singularities[s.index].carrier)};
        }
        if (s.kind == Selection::Kind::Carrier) {
            field.carriers[s.index].path = offsetTrack(field.carriers[s.index].path, delta);
        } else if (s.kind == Selection::Kind::Singularity) {
            field.singularities[s.index].center =
                offsetTrack(field.singularities[s.index].center, delta);
        }
        fieldEdited();
    }
    void toggleSourceHole(std::size_t i) {
        Singularity& s = scene_.world.field.singularities[i];
        if (s.kind == SingularityKind::Source) {
            s.kind = SingularityKind::Hole;
        } else if (s.kind == SingularityKind::Hole) {
            s.kind = SingularityKind::Source;
        }
        fieldEdited();
    }
    Selection findByName(const std::string& name) const {
        const FlowField& field = scene_.world.field;
        for (std::size_t c = 0; c < field.carriers.size(); ++c) {
            if (field.carriers[c].name == name) return {Selection::Kind::Carrier, c};
        }
        for (std::size_t i = 0; i < field.singularities.size(); ++i) {
            if (field.singularities[i].name == name) return {Selection::Kind::Singularity, i};
        }
        return {};
    }
    // The fish or local singularity drawn nearest to a pixel, within 30 pixels.
    Selection pick(double px, double py) const {
        const FlowField& field = scene_.world.field;
        Selection best;
        double bestDistance = 30.0;
        auto consider = [&](Selection s) {
            double x = 0.0, y = 0.0;
            if (!render::projectToImage(camera(), width_, height_, positionOf(s), x, y)) return;
            const double d = std::hypot(x - px, y - py);
            if (d < bestDistance) {
                bestDistance = d;
                best = s;
            }
        };
        for (std::size_t c = 0; c < field.carriers.size(); ++c) {
            consider({Selection::Kind::Carrier, c});
        }
        for (std::size_t i = 0; i < field.singularities.size(); ++i) {
            if (field.singularities[i].kind != SingularityKind::Directional &&
                field.singularities[i].carrier < 0) {
                consider({Selection::Kind::Singularity, i});
            }
        }
        return best;
    }

    // ---- camera -----------------------------------------------------------------------------
    render::Camera camera() const {
        render::Camera c;
        c.target = target_;
        c.fovDegrees = fov_;
        c.position =
            target_ + distance_ * Vec3(std::cos(pitch_) * std::sin(yaw_),
                                       -std::cos(pitch_) * std::cos(yaw_), std::sin(pitch_));
        return c;
    }
    void setCamera(const render::Camera& c) {
        target_ = c.target;
        fov_ = c.fovDegrees;
        const Vec3 d = c.position - c.target;
        distance_ = std::max(glm::length(d), 1e-3);
        pitch_ = std::asin(std::clamp(d.z / distance_, -1.0, 1.0));
        yaw_ = std::atan2(d.x, -d.y);
    }
    // The ray from the eye through pixel (px, py).
    Vec3 rayThrough(double px, double py) const {
        const render::Camera c = camera();
        const Vec3 forward = glm::normalize(c.target - c.position);
        const Vec3 right = glm::normalize(glm::cross(forward, c.up));
        const Vec3 up = glm::cross(right, forward);
        const double t = std::tan(glm::radians(c.fovDegrees) * 0.5);
        const double aspect = double(width_) / height_;
        return glm::normalize(forward + (2.0 * px / width_ - 1.0) * aspect * t * right +
                              (1.0 - 2.0 * py / height_) * t * up);
    }
    bool pointOnGrabPlane(double px, double py, Vec3& point) const {
        const render::Camera c = camera();
        const Vec3 ray = rayThrough(px, py);
        const double denominator = glm::dot(ray, grabNormal_);
        if (std::abs(denominator) < 1e-9) return false;
        point = c.position + ray * (glm::dot(grabPoint_ - c.position, grabNormal_) / denominator);
        return true;
    }

    void handleMouse(GLFWwindow* window);
    void drawPanels();
    bool screenshot(const std::string& path, std::string& error) const;
    bool saveScene(std::string& error);

    Options options_;
    Scene scene_;
    std::string sceneText_;
    std::unique_ptr<World> world_;
    Timeline timeline_;
    std::unique_ptr<render::Renderer> renderer_;
    double time_ = 0.0, blend_ = 1.0, msPerStep_ = 0.0, fps_ = 0.0;
    bool playing_ = true, stepOnce_ = false, showUi_ = true;
    int width_ = 1280, height_ = 720;
    render::DrawOptions draw_;
    // Marine snow, made the first time it is switched on; it drifts with the edited field.
    bool showSnow_ = false;
    std::optional<MarineSnow> snow_;
    Selection selected_;
    bool grabbing_ = false, orbiting_ = false, panning_ = false;
    Vec3 grabPoint_{0}, grabNormal_{0, 0, 1};
    double lastX_ = 0.0, lastY_ = 0.0;
    Vec3 target_{0};
    double yaw_ = 0.0, pitch_ = 0.5, distance_ = 2.0, fov_ = 40.0;
    double stiffnessScale_ = 1.0;
    std::vector<Group> groups_;
    char savePath_[1024] = {};
    std::string status_;
};

void Viewer::handleMouse(GLFWwindow* window) {
    double x = 0.0, y = 0.0;
    glfwGetCursorPos(window, &x, &y);
    int windowW = 1, windowH = 1;
    glfwGetWindowSize(window, &windowW, &windowH);
    x *= double(width_) / std::max(windowW, 1);  // to framebuffer pixels
    y *= double(height_) / std::max(windowH, 1);
    const ImGuiIO& io = ImGui::GetIO();
    const bool left = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                       glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    const bool shift = glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS;
    if (!left) grabbing_ = orbiting_ = false;
    if (!right && !(left && shift)) panning_ = false;
    if (io.WantCaptureMouse && !grabbing_ && !orbiting_ && !panning_) {
        lastX_ = x;
        lastY_ = y;
        return;
    }
    const bool pressed = left && !grabbing_ && !orbiting_ && !panning_;
    if (pressed && !shift) {
        const Selection hit = pick(x, y);
        if (hit.any()) {
            selected_ = hit;
            grabbing_ = true;
            grabPoint_ = positionOf(hit);
            grabNormal_ = glm::normalize(camera().position - camera().target);
        } else {
            orbiting_ = true;
        }
    } else if ((right || (left && shift)) && !panning_ && !grabbing_ && !orbiting_) {
        panning_ = true;
    }
    const double dx = x - lastX_, dy = y - lastY_;
    if (grabbing_) {
        Vec3 point;
        if (pointOnGrabPlane(x, y, point)) {
            moveObject(selected_, point - grabPoint_);
            grabPoint_ = point;
        }
    } else if (orbiting_) {
        yaw_ -= dx * 0.005;
        pitch_ = std::clamp(pitch_ + dy * 0.005, -1.5, 1.5);
    } else if (panning_) {
        const render::Camera c = camera();
        const Vec3 forward = glm::normalize(c.target - c.position);
        const Vec3 side = glm::normalize(glm::cross(forward, c.up));
        const Vec3 up = glm::cross(side, forward);
        const double scale = distance_ * 2.0 * std::tan(glm::radians(fov_) * 0.5) / height_;
        target_ += (-dx * side + dy * up) * scale;
    }
    if (!io.WantCaptureMouse && io.MouseWheel != 0.0f) {
        distance_ *= std::pow(0.9, double(io.MouseWheel));
    }
    lastX_ = x;
    lastY_ = y;
}

void Viewer::drawPanels() {
    // HUD.
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.45f);
    ImGui::Begin("hud", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoInputs);
    ImGui::Text("%.0f fps   %.2f ms/step   t = %.2f s", fps_, msPerStep_, time_);
    ImGui::Text("%zu fibers, %zu nodes, %llu skin vertices", world_->fiberCount(),
                world_->totalNodeCount(),
                static_cast<unsigned long long>(renderer_->fiberVertexCount()));
    if (!status_.empty()) ImGui::TextUnformatted(status_.c_str());
    ImGui::End();

    ImGui::SetNextWindowPos(ImVec2(float(width_) - 330.0f, 10), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(320, float(height_) - 20.0f), ImGuiCond_FirstUseEver);
    ImGui::Begin(scene_.name.c_str());
    bool rebuildNeeded = false;
    if (ImGui::CollapsingHeader("Playback", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (ImGui::Button(playing_ ? "Pause (space)" : "Play (space)")) playing_ = !playing_;
        ImGui::SameLine();
        if (ImGui::Button("Step (S)")) stepOnce_ = true;
        float t = float(time_);
        const float end = float(std::max(scene_.duration, time_));
        if (ImGui::SliderFloat("time", &t, 0.0f, end, "%.2f s")) {
            seek(t);
        }
    }
    if (ImGui::CollapsingHeader("Display", ImGuiTreeNodeFlags_DefaultOpen)) {
        enumCombo("colour", draw_.colouring);
        ImGui::Checkbox("singularities", &draw_.singularities);
        ImGui::Checkbox("field arrows", &draw_.fieldArrows);
        ImGui::Checkbox("marine snow", &showSnow_);
        // The quality switches: both off keep the frame as cheap as before shadows and detail.
        ImGui::Checkbox("shadows (quality)", &draw_.shadows);
        ImGui::Checkbox("patterns, sand, light shafts (quality)", &draw_.detail);
        float h = float(draw_.fieldPlaneHeight);
        if (ImGui::SliderFloat("arrow plane z", &h, float(target_.z - distance_ * 0.5),
                               float(target_.z + distance_ * 0.5), "%.3f m")) {
            draw_.fieldPlaneHeight = h;
        }
        float fog = draw_.fogDensity < 0.0f ? float(0.35 / distance_) : draw_.fogDensity;
        if (ImGui::SliderFloat("fog", &fog, 0.0f, float(3.0 / distance_), "%.3f /m")) {
            draw_.fogDensity = fog;
        }
    }
    WorldSettings& settings = scene_.world.settings;
    if (ImGui::CollapsingHeader("Solver and fluid", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (enumCombo("mode", settings.solver.mode)) {
            world_->setSolverMode(settings.solver.mode);  // live, keeps the shape
        }
        // The range excludes 0 (no motion at all); the slider stops short of it.
        constexpr SettingRange kRelaxation = SolverSettings::kRelaxationRange;
        float relaxation = float(settings.solver.relaxation);
        if (ImGui::SliderFloat("relaxation", &relaxation, float(kRelaxation.min + 0.05),
                               float(kRelaxation.max))) {
            settings.solver.relaxation = relaxation;
        }
        rebuildNeeded |= ImGui::IsItemDeactivatedAfterEdit();
        if (enumCombo("drag", settings.fluid.drag)) rebuildNeeded = true;
        float density = float(settings.fluid.density);
        if (ImGui::SliderFloat("fluid density", &density, 500.0f, 2000.0f, "%.0f kg/m^3")) {
            settings.fluid.density = density;
        }
        rebuildNeeded |= ImGui::IsItemDeactivatedAfterEdit();
        float k = float(stiffnessScale_);
        if (ImGui::SliderFloat("K x (all)", &k, 0.05f, 20.0f, "%.2f",
                               ImGuiSliderFlags_Logarithmic)) {
            stiffnessScale_ = k;
        }
        rebuildNeeded |= ImGui::IsItemDeactivatedAfterEdit();
    }
    if (ImGui::CollapsingHeader("Species and plants", ImGuiTreeNodeFlags_DefaultOpen)) {
        // K and n per group of fibers (eq. 11: k = r^n K), on top of the K factor above.
        for (std::size_t i = 0; i < groups_.size(); ++i) {
            Group& g = groups_[i];
            ImGui::PushID(int(i));
            ImGui::Text("%s (%zu)", g.name.c_str(), g.fibers);
            float k = float(g.stiffnessScale);
            if (ImGui::SliderFloat("K x", &k, 0.05f, 20.0f, "%.2f", ImGuiSliderFlags_Logarithmic)) {
                g.stiffnessScale = k;
            }
            rebuildNeeded |= ImGui::IsItemDeactivatedAfterEdit();
            float n = float(g.exponent > 0.0 ? g.exponent : g.originalExponent);
            if (ImGui::SliderFloat("n", &n, 0.5f, 6.0f)) g.exponent = n;
            rebuildNeeded |= ImGui::IsItemDeactivatedAfterEdit();
            ImGui::PopID();
        }
    }
    FlowField& field = scene_.world.field;
    if (ImGui::CollapsingHeader("Singularities", ImGuiTreeNodeFlags_DefaultOpen)) {
        for (std::size_t i = 0; i < field.singularities.size(); ++i) {
            const Singularity& s = field.singularities[i];
            const bool isSelected =
                selected_.kind == Selection::Kind::Singularity && selected_.index == i;
            const std::string label = fmt::format("{} ({})##s{}", s.name, nameOf(s.kind), i);
            if (ImGui::Selectable(label.c_str(), isSelected)) {
                selected_ = {Selection::Kind::Singularity, i};
            }
        }
        for (std::size_t c = 0; c < field.carriers.size(); ++c) {
            const bool isSelected =
                selected_.kind == Selection::Kind::Carrier && selected_.index == c;
            const std::string label = fmt::format("fish {}##c{}", field.carriers[c].name, c);
            if (ImGui::Selectable(label.c_str(), isSelected)) {
                selected_ = {Selection::Kind::Carrier, c};
            }
        }
        if (selected_.kind == Selection::Kind::Singularity) {
            Singularity& s = field.singularities[selected_.index];
            ImGui::Separator();
            ImGui::Text("%s", s.name.c_str());
            if (s.kind == SingularityKind::Source || s.kind == SingularityKind::Hole) {
                if (ImGui::Button("Toggle Source / Hole (T)")) toggleSourceHole(selected_.index);
            }
            // Editing a key-framed value replaces its track by the constant shown.
            float phi = float(s.phi.at(time_));
            const bool directional = s.kind == SingularityKind::Directional;
            if (ImGui::DragFloat(directional ? "Phi (m/s)" : "Phi (m^3/s)", &phi,
                                 std::max(std::abs(phi) * 0.01f, 1e-5f))) {
                s.phi.set(phi);
                fieldEdited();
            }
            if (!directional) {
                float phiMax = float(s.phiMax.at(time_));
                if (ImGui::DragFloat("Phi_max (m/s)", &phiMax, std::max(phiMax * 0.01f, 1e-5f),
                                     1e-5f, 1e6f)) {
                    s.phiMax.set(std::max(double(phiMax), 1e-6));
                    fieldEdited();
                }
            } else {
                const Vec3 d = s.axis.at(time_);
                float angle = float(std::atan2(d.y, d.x) * 180.0 / std::numbers::pi);
                if (ImGui::SliderFloat("current heading", &angle, -180.0f, 180.0f, "%.0f deg")) {
                    const double a = double(angle) * std::numbers::pi / 180.0;
                    s.axis.set(Vec3(std::cos(a), std::sin(a), d.z));
                    fieldEdited();
                }
            }
        }
    }
    if (ImGui::CollapsingHeader("File")) {
        ImGui::InputText("path", savePath_, sizeof savePath_);
        if (ImGui::Button("Save scene")) {
            std::string error;
            status_ = saveScene(error) ? fmt::format("saved {}", savePath_)
                                       : fmt::format("not saved: {}", error);
        }
    }
    ImGui::End();
    if (rebuildNeeded) rebuild(time_);
}

bool Viewer::screenshot(const std::string& path, std::string& error) const {
    render::Image image;
    image.width = width_;
    image.height = height_;
    image.rgba.resize(std::size_t(width_) * std::size_t(height_) * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
    const std::size_t row = std::size_t(width_) * 4;
    for (int y = 0; y < height_ / 2; ++y) {
        std::swap_ranges(image.rgba.begin() + std::ptrdiff_t(std::size_t(y) * row),
                         image.rgba.begin() + std::ptrdiff_t(std::size_t(y + 1) * row),
                         image.rgba.begin() + std::ptrdiff_t(std::size_t(height_ - 1 - y) * row));
    }
    for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
    return render::writePng(image, path, error);
}

bool Viewer::saveScene(std::string& error) {
    Scene saved = scene_;
    // The current view becomes the scene's camera.
    SceneCamera c;
    c.position = camera().position;
    c.target = camera().target;
    c.fovDegrees = camera().fovDegrees;
    saved.camera = c;
    const std::string text = rewriteScene(sceneText_, saved, error);
    if (text.empty()) return false;
    OutputFile file(savePath_);
    file.write(text.data(), text.size());
    return file.commit(error);
}

int Viewer::run() {
    if (!glfwInit()) {
        std::cerr << "anemone view: error: no display: set DISPLAY, or run it under xvfb-run -a "
                     "(anemone render needs no display)\n";
        return kExitFailure;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_SAMPLES, 4);
    const bool scripted = !options_.screenshot.empty();
    width_ = options_.size.width;
    height_ = options_.size.height;
    const std::string title = fmt::format("anemone - {}", scene_.name);
    GLFWwindow* window = glfwCreateWindow(width_, height_, title.c_str(), nullptr, nullptr);
    if (window == nullptr) {
        std::cerr << "anemone view: error: cannot open an OpenGL 4.5 window\n";
        glfwTerminate();
        return kExitFailure;
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(scripted ? 0 : 1);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left behind
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 450 core");

    int exit = kExitOk;
    {
        rebuild(0.0);
        setCamera(cameraAt(options_.camera, scene_,
                           render::frameWorld(*world_, double(width_) / height_), 0.0));
        draw_.fieldPlaneHeight = target_.z;

        Selection dragTarget;
        Vec3 dragDelta{0};
        if (!options_.drag.empty()) {
            const auto colon = options_.drag.rfind(':');
            dragTarget = findByName(options_.drag.substr(0, colon));
            std::sscanf(options_.drag.c_str() + colon + 1, "%lf,%lf,%lf", &dragDelta.x,
                        &dragDelta.y, &dragDelta.z);
            if (!dragTarget.any()) {
                std::cerr << fmt::format(
                    "anemone view: error: --drag: no fish or singularity named \"{}\"\n",
                    options_.drag.substr(0, colon));
                exit = kExitBadInput;
            }
        }
        const long long dragFirst = options_.frames / 4, dragLast = options_.frames / 2;
        auto last = Clock::now();
        for (long long frame = 0; exit == kExitOk && !glfwWindowShouldClose(window); ++frame) {
            glfwPollEvents();
            glfwGetFramebufferSize(window, &width_, &height_);
            if (width_ < 1 || height_ < 1) continue;
            const auto now = Clock::now();
            const double elapsed = std::chrono::duration<double>(now - last).count();
            last = now;
            fps_ = fps_ > 0.0 ? 0.9 * fps_ + 0.1 / std::max(elapsed, 1e-6) : 1.0 / elapsed;

            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            if (!ImGui::GetIO().WantCaptureKeyboard) {
                if (ImGui::IsKeyPressed(GLFW_KEY_SPACE)) playing_ = !playing_;
                if (ImGui::IsKeyPressed(GLFW_KEY_S)) stepOnce_ = true;
                if (ImGui::IsKeyPressed(GLFW_KEY_H)) showUi_ = !showUi_;
                if (ImGui::IsKeyPressed(GLFW_KEY_T) &&
                    selected_.kind == Selection::Kind::Singularity) {
                    toggleSourceHole(selected_.index);
                }
                if (ImGui::IsKeyPressed(GLFW_KEY_P)) {
                    std::string error;
                    const std::string path = fmt::format("anemone-{:.2f}s.png", time_);
                    status_ = screenshot(path, error) ? "wrote " + path : error;
                }
                if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE)) glfwSetWindowShouldClose(window, 1);
            }
            if (!scripted) handleMouse(window);
            if (scripted && dragTarget.any() && frame >= dragFirst && frame < dragLast) {
                moveObject(dragTarget, dragDelta / double(std::max(dragLast - dragFirst, 1LL)));
            }
            const double frameTime = scripted ? 1.0 / options_.fps : std::min(elapsed, 0.1);
            if (playing_ || stepOnce_) {
                advance(stepOnce_ && !playing_ ? world_->time() + world_->settings().solver.timeStep
                                               : time_ + frameTime);
                stepOnce_ = false;
            }
            if (showUi_) drawPanels();
            ImGui::Render();

            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            render::DrawOptions draw = draw_;
            if (selected_.kind == Selection::Kind::Singularity) {
                draw.highlightSingularity = int(selected_.index);
            }
            if (showSnow_) {
                if (!snow_) snow_.emplace(marineSnowAround(*world_, kSnowSpecks), time_);
                snow_->advanceTo(world_->field(), time_);
                draw.marineSnow = snow_->positions();
            }
            renderer_->draw(*world_, camera(), width_, height_, blend_, time_, draw);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            if (scripted && frame + 1 >= options_.frames) {
                std::string error;
                if (!screenshot(options_.screenshot, error)) {
                    std::cerr << fmt::format("{}: error: {}\n", options_.screenshot, error);
                    exit = kExitFailure;
                } else {
                    fmt::print("wrote {} after {} frames (t = {:.3f} s)\n", options_.screenshot,
                               frame + 1, time_);
                }
                if (exit == kExitOk && !options_.save.empty()) {
                    if (saveScene(error)) {
                        fmt::print("saved the edited scene to {}\n", options_.save);
                    } else {
                        std::cerr << fmt::format("{}: error: {}\n", options_.save, error);
                        exit = kExitFailure;
                    }
                }
                break;
            }
            glfwSwapBuffers(window);
        }
        renderer_.reset();
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return exit;
}

}  // namespace

void addViewCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "view",
        "The real-time viewer: left-drag orbits (or drags the fish or singularity under the "
        "mouse), right- or shift-drag pans, the wheel zooms; space plays and pauses, S steps, "
        "T toggles the selected Source/Hole, H hides the panels, P saves a screenshot");
    auto o = std::make_shared<Options>();
    cmd->add_option("scene", o->scene, "Scene file (.toml)")->required();
    addSizeOption(*cmd, o->size);
    addCameraOption(*cmd, o->camera);
    auto* shot = cmd->add_option("--screenshot", o->screenshot,
                                 "Run --frames frames, write the last to this PNG and exit");
    cmd->add_option("--frames", o->frames, "Frames to run with --screenshot")
        ->check(numberIn(1LL, 1000000LL))
        ->needs(shot);
    cmd->add_option("--fps", o->fps, "With --screenshot: simulated frames per second")
        ->check(numberIn(1.0, 240.0));
    cmd->add_option("--drag", o->drag,
                    "With --screenshot: NAME:DX,DY,DZ drags the fish or singularity NAME by this "
                    "offset (m) during the second quarter of the frames")
        ->needs(shot);
    cmd->add_option("--save", o->save,
                    "With --screenshot: also save the edited scene there at the end (what the "
                    "Save button writes)")
        ->needs(shot);
    cmd->add_flag("--hide-ui", o->hideUi, "Start with the panels hidden (H shows them)");
    addThreadsOption(*cmd, o->threads);
    addSceneFlags(*cmd, o->sceneFlags);
    cmd->callback([o] {
        if (!o->screenshot.empty() && o->frames < 1) o->frames = 30;
        auto scene = loadSceneOrReport(o->scene, o->sceneFlags);
        if (!scene) return;  // reported, exit code 2
        const SceneCost cost = estimateCost(scene->world);
        if (!fitsMemoryBudget(o->scene, o->sceneFlags, cost, cost.renderBytes,
                              "the viewer on this scene")) {
            exitCode() = kExitBadInput;
            return;
        }
        std::ifstream in(o->scene, std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        scene->world.settings.solver.threads = o->threads;
        Viewer viewer(*o, std::move(*scene), text.str());
        exitCode() = viewer.run();
    });
}

}  // namespace anemone::cli
