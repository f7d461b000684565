// anemone render SCENE -o OUT: headless renders (EGL surfaceless, no display or GPU needed) to an
// H.264 .mp4 (through ffmpeg), one .png (the last frame), or a folder of numbered PNG frames.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "common.hpp"
#include "view_common.hpp"

namespace anemone::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

bool endsWith(const std::string& s, const char* suffix) {
    const std::string t(suffix);
    return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

// H.264 through an ffmpeg child reading raw RGBA frames on its stdin, into a temporary file
// renamed onto the target when the encoder finished cleanly.
class VideoEncoder {
public:
    VideoEncoder(fs::path target, int width, int height, double fps)
        : target_(std::move(target)), temporary_(target_) {
        temporary_ += fmt::format(".tmp-{}", ::getpid());
        const std::string command = fmt::format(
            "ffmpeg -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgba -s {}x{} -r {} "
            "-i - -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -preset "
            "medium -crf 20 -movflags +faststart -f mp4 '{}'",
            width, height, fps, temporary_.string());
        pipe_ = ::popen(command.c_str(), "w");
    }
    ~VideoEncoder() {
        if (pipe_) ::pclose(pipe_);
        std::error_code ec;
        if (!committed_) fs::remove(temporary_, ec);
    }
    [[nodiscard]] bool isOpen() const { return pipe_ != nullptr; }
    bool write(const render::Image& image) {
        return std::fwrite(image.rgba.data(), 1, image.rgba.size(), pipe_) == image.rgba.size();
    }
    bool commit(std::string& error) {
        const int status = ::pclose(pipe_);
        pipe_ = nullptr;
        if (status != 0) {
            error = fmt::format("ffmpeg failed (status {})", status);
            return false;
        }
        std::error_code ec;
        fs::rename(temporary_, target_, ec);
        if (ec) {
            error = ec.message();
            return false;
        }
        committed_ = true;
        return true;
    }

private:
    fs::path target_, temporary_;
    std::FILE* pipe_ = nullptr;
    bool committed_ = false;
};

bool haveFfmpeg() {
    return std::system("command -v ffmpeg > /dev/null 2>&1") == 0;
}

void progress(int done, int total, double elapsed) {
    if (!::isatty(STDERR_FILENO)) return;
    constexpr int kWidth = 30;
    const int filled = total > 0 ? done * kWidth / total : kWidth;
    const double eta = done > 0 ? elapsed / done * (total - done) : 0.0;
    std::cerr << fmt::format("\rrender [{:<{}}] {:3d}% {}/{} frames, ETA {:.1f} s ",
                             std::string(std::size_t(filled), '#'), kWidth,
                             total > 0 ? done * 100 / total : 100, done, total, eta);
    if (done == total) std::cerr << '\n';
}

}  // namespace

void addRenderCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "render",
        "Render a scene headless (no display or GPU needed) to OUT.mp4 (H.264 via ffmpeg), "
        "OUT.png (the last frame) or a folder of PNG frames");
    struct Options {
        std::string scene, out, poster, colouring = "look";
        long long frames = -1;
        double duration = -1.0, fps = 30.0;
        int samples = 4, threads = 0;
        bool gizmos = false, allowUnknownKeys = false;
        ImageSize size;
        CameraOption camera;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("scene", o->scene, "Scene file (.toml)")->required();
    cmd->add_option("-o,--out", o->out,
                    "OUT.mp4, OUT.png, or a folder (created) for frame_00000.png, ...")
        ->required();
    auto* frames = cmd->add_option("--frames,-n", o->frames, "Number of frames")
                       ->check(CLI::Range(1LL, 1000000LL));
    cmd->add_option("--duration,-d", o->duration, "Seconds of video (default: the scene's)")
        ->check(CLI::Range(0.0, 1e5))
        ->excludes(frames);
    cmd->add_option("--fps", o->fps, "Frames per second (default 30)")
        ->check(CLI::Range(1.0, 240.0));
    addSizeOption(*cmd, o->size);
    addCameraOption(*cmd, o->camera);
    cmd->add_option("--samples", o->samples, "Multisample antialiasing samples (1 = off)")
        ->check(CLI::Range(1, 16));
    cmd->add_option("--colour", o->colouring,
                    "Fiber colours: look (the species') or moment (transmitted moment, fig. 11)")
        ->check(CLI::IsMember({"look", "moment"}));
    cmd->add_flag("--singularities", o->gizmos, "Draw the singularities as spheres (figure 1)");
    cmd->add_option("--poster", o->poster, "Also write the last frame to this PNG");
    cmd->add_option("--threads,-j", o->threads, "Worker threads (0 = all cores)")
        ->check(CLI::Range(0, 1024));
    cmd->add_flag("--allow-unknown-keys", o->allowUnknownKeys,
                  "Report unknown keys as warnings only, instead of failing");
    cmd->callback([o] {
        auto scene = loadSceneOrReport(o->scene, o->allowUnknownKeys);
        if (!scene) {
            exitCode() = kExitBadInput;
            return;
        }
        const bool video = endsWith(o->out, ".mp4"), single = endsWith(o->out, ".png");
        const fs::path out(o->out);
        if (!video && !single) {
            std::error_code ec;
            fs::create_directories(out, ec);
            if (ec || !fs::is_directory(out)) {
                std::cerr << fmt::format("{}: error: cannot create the frame folder: {}\n", o->out,
                                         ec ? ec.message() : "a file of that name exists");
                exitCode() = kExitBadInput;
                return;
            }
        } else if (!out.parent_path().empty() && !fs::is_directory(out.parent_path())) {
            std::cerr << fmt::format("{}: error: the folder {} does not exist\n", o->out,
                                     out.parent_path().string());
            exitCode() = kExitBadInput;
            return;
        }
        if (video && !haveFfmpeg()) {
            std::cerr << "anemone render: error: .mp4 output needs ffmpeg on the PATH (Debian: "
                         "apt-get install ffmpeg); or write PNG frames to a folder\n";
            exitCode() = kExitFailure;
            return;
        }
        const double duration = o->duration >= 0.0 ? o->duration : scene->duration;
        const int frameCount =
            int(o->frames > 0 ? o->frames : std::max(1LL, std::llround(duration * o->fps)));

        scene->world.settings.solver.threads = o->threads;
        World world(scene->world);
        const double dt = world.settings().solver.timeStep;
        std::unique_ptr<render::OffscreenContext> context;
        try {
            context = std::make_unique<render::OffscreenContext>();
        } catch (const std::exception& e) {
            std::cerr << "anemone render: error: " << e.what() << '\n';
            exitCode() = kExitFailure;
            return;
        }
        const int width = o->size.width, height = o->size.height;
        render::Framebuffer target(width, height, o->samples);
        render::Renderer renderer(world, {8, o->threads});
        const render::Camera framing = render::frameWorld(world, double(width) / height);
        render::DrawOptions options;
        options.colouring = o->colouring == "moment" ? render::FiberColouring::Moment
                                                     : render::FiberColouring::Look;
        options.singularities = o->gizmos;

        std::unique_ptr<VideoEncoder> encoder;
        if (video) {
            std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg shows as a failed write, not a crash
            encoder = std::make_unique<VideoEncoder>(out, width, height, o->fps);
            if (!encoder->isOpen()) {
                std::cerr << fmt::format("{}: error: cannot start ffmpeg\n", o->out);
                exitCode() = kExitFailure;
                return;
            }
        }
        std::cerr << fmt::format(
            "render {}: {} frames at {:g} fps, {}x{}, {} samples; {} fibers, {} nodes, {} skin "
            "vertices; {}\n",
            o->scene, frameCount, o->fps, width, height, o->samples, world.fiberCount(),
            world.totalNodeCount(), renderer.fiberVertexCount(), context->description());

        FrameClock clock(dt);
        double simulateS = 0.0, skinMs = 0.0, drawMs = 0.0, outputS = 0.0;
        std::uint64_t steps = 0;
        renderer.capture(world);
        render::Image image;
        std::string error;
        const auto started = Clock::now();
        for (int frame = 0; frame < frameCount; ++frame) {
            // One frame: for a single PNG only the last one.
            const int index = single ? frameCount - 1 : frame;
            const double time = index / o->fps;
            const double blend = clock.advance(
                world, time,
                [&] {
                    const auto s = Clock::now();
                    world.step(dt);
                    simulateS += secondsSince(s);
                    ++steps;
                },
                [&] {
                    renderer.capture(world);
                    skinMs += renderer.timings().skinMs;
                });
            target.bind();
            renderer.draw(world, cameraAt(o->camera, *scene, framing, time), width, height, blend,
                          time, options);
            const auto readStart = Clock::now();
            image = target.read();
            drawMs += renderer.timings().drawMs + 1e3 * secondsSince(readStart);
            const auto s = Clock::now();
            bool ok = true;
            if (video) {
                ok = encoder->write(image);
                if (!ok) error = "ffmpeg stopped reading frames";
            } else if (!single) {
                ok = render::writePng(image, out / fmt::format("frame_{:05d}.png", index), error);
            }
            outputS += secondsSince(s);
            if (!ok) {
                std::cerr << fmt::format("{}: error: {}\n", o->out, error);
                exitCode() = kExitFailure;
                return;
            }
            progress(frame + 1, single ? 1 : frameCount, secondsSince(started));
            if (single) break;
        }
        const auto s = Clock::now();
        const bool ok = video    ? encoder->commit(error)
                        : single ? render::writePng(image, out, error)
                                 : true;
        if (ok && !o->poster.empty() && !render::writePng(image, o->poster, error)) {
            std::cerr << fmt::format("{}: error: {}\n", o->poster, error);
            exitCode() = kExitFailure;
            return;
        }
        outputS += secondsSince(s);
        if (!ok) {
            std::cerr << fmt::format("{}: error: {}\n", o->out, error);
            exitCode() = kExitFailure;
            return;
        }
        const int drawn = single ? 1 : frameCount;
        const double total = secondsSince(started);
        fmt::print(
            "rendered {} frames in {:.2f} s ({:.2f} frames/s): per frame {:.2f} ms simulate "
            "({} steps of {:g} s), {:.2f} ms skin, {:.2f} ms draw and read back, {:.2f} ms {}\n",
            drawn, total, drawn / total, 1e3 * simulateS / drawn, steps, dt, skinMs / drawn,
            drawMs / drawn, 1e3 * outputS / drawn, video ? "encode" : "PNG");
        fmt::print("wrote {}{}\n", o->out, o->poster.empty() ? "" : " and " + o->poster);
    });
}

}  // namespace anemone::cli
