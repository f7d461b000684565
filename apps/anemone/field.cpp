// anemone field SCENE [--time T]: velocities at points read from standard input.
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <iostream>

#include "common.hpp"

namespace anemone::cli {
namespace {

// Parses "x y z" (spaces or tabs); false when the line is not exactly three numbers.
bool parsePoint(const std::string& line, Vec3& out) {
    const char* p = line.data();
    const char* end = p + line.size();
    for (int k = 0; k < 3; ++k) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == ',')) ++p;
        double v = 0.0;
        const auto [next, ec] = std::from_chars(p, end, v);
        if (ec != std::errc() || next == p || !std::isfinite(v)) return false;
        out[k] = v;
        p = next;
    }
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    return p == end;
}

// A line is read up to a bound, so that input with no newline cannot take all memory.
constexpr std::size_t kLongestLine = 1 << 16;

/// The next line without its newline; false at the end. `tooLong`: it passed kLongestLine.
bool readBoundedLine(std::istream& in, std::string& line, bool& tooLong) {
    line.clear();
    tooLong = false;
    std::streambuf& buffer = *in.rdbuf();
    for (int c = buffer.sbumpc(); c != std::char_traits<char>::eof(); c = buffer.sbumpc()) {
        if (c == '\n') return true;
        if (line.size() == kLongestLine) {
            tooLong = true;
            return true;
        }
        line.push_back(static_cast<char>(c));
    }
    return !line.empty();
}

}  // namespace

void addFieldCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "field",
        "Read points 'x y z' (m), one per line, from standard input and print the fluid "
        "velocity 'vx vy vz' (m/s) at each, with 17 significant digits");
    struct Options {
        std::string scene;
        double time = 0.0;
        SceneFlags sceneFlags;
    };
    auto options = std::make_shared<Options>();
    cmd->add_option("scene", options->scene, "Scene file (.toml)")->required();
    cmd->add_option("--time,-t", options->time, "Time at which to evaluate the field, s")
        ->check(numberIn(-1e12, 1e12))
        ->capture_default_str();
    addSceneFlags(*cmd, options->sceneFlags);
    cmd->callback([options] {
        const auto scene = loadSceneOrReport(options->scene, options->sceneFlags);
        if (!scene) return;  // reported, exit code 2
        const FieldSnapshot snapshot = scene->world.field.snapshot(options->time);
        std::string line;
        std::string out;
        std::size_t lineNumber = 0;
        bool tooLong = false;
        while (readBoundedLine(std::cin, line, tooLong)) {
            ++lineNumber;
            if (tooLong) {
                std::cout << out << std::flush;
                std::cerr << fmt::format(
                    "<stdin>:{}: error: a line longer than {} bytes; a point is three numbers "
                    "'x y z'\n",
                    lineNumber, kLongestLine);
                exitCode() = kExitBadInput;
                return;
            }
            const auto first = line.find_first_not_of(" \t\r");
            if (first == std::string::npos || line[first] == '#') continue;  // blank or comment
            Vec3 p;
            if (!parsePoint(line, p)) {
                std::cout << out << std::flush;
                std::cerr << fmt::format(
                    "<stdin>:{}: error: expected three numbers 'x y z', got '{}'\n", lineNumber,
                    line);
                exitCode() = kExitBadInput;
                return;
            }
            const Vec3 v = sampleVelocity(snapshot, p);
            out += fmt::format("{:.17g} {:.17g} {:.17g}\n", v.x, v.y, v.z);
            if (out.size() > (1u << 16)) {
                std::cout << out;
                out.clear();
            }
        }
        std::cout << out << std::flush;
    });
}

}  // namespace anemone::cli
