#include "common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <iostream>

namespace anemone::cli {

int& exitCode() {
    static int code = kExitOk;
    return code;
}

std::optional<Scene> loadSceneOrReport(const std::string& path, bool allowUnknownKeys) {
    SceneLoadResult result = loadSceneFile(path);
    for (const Diagnostic& d : result.diagnostics) std::cerr << d.format() << '\n';
    if (result.hasErrors()) return std::nullopt;
    if (result.hasUnknownKeys() && !allowUnknownKeys) {
        std::cerr << fmt::format(
            "{}: error: unknown keys (see the warnings above); fix them or pass "
            "--allow-unknown-keys to ignore them\n",
            path);
        return std::nullopt;
    }
    return std::move(result.scene);
}

AtomicOutputFile::AtomicOutputFile(std::filesystem::path target) : target_(std::move(target)) {
    temporary_ = target_;
    temporary_ += fmt::format(".tmp-{}", ::getpid());
    stream_.open(temporary_, std::ios::binary | std::ios::trunc);
}

AtomicOutputFile::~AtomicOutputFile() {
    if (committed_) return;
    stream_.close();
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
}

bool AtomicOutputFile::commit(std::string& error) {
    stream_.flush();
    if (!stream_) {
        error = "writing failed (disk full?)";
        return false;
    }
    stream_.close();
    std::error_code ec;
    std::filesystem::rename(temporary_, target_, ec);
    if (ec) {
        error = ec.message();
        return false;
    }
    committed_ = true;
    return true;
}

}  // namespace anemone::cli
