// Files written in full or not at all (anemone/output_file.hpp), on src/io/replace_file.hpp.
#include <anemone/output_file.hpp>

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "../io/replace_file.hpp"

namespace anemone {

OutputFile::OutputFile(std::filesystem::path target, Staging staging)
    : target_(std::move(target)), staging_(staging) {
    if (staging_ == Staging::Direct) {
        path_ = target_;
        file_ = std::fopen(path_.c_str(), "wb");
        if (!file_) fail(fmt::format("cannot write {}: {}", path_.string(), std::strerror(errno)));
        return;
    }
    std::string error;
    const auto resolved = detail::resolveOutput(target_, error);
    const auto temporary =
        resolved ? detail::createTemporary(*resolved, false, "", error) : std::nullopt;
    if (!temporary) {
        fail(fmt::format("cannot write {}: {}", target_.string(), error));
        return;
    }
    resolved_ = std::make_unique<detail::OutputTarget>(*resolved);
    temporary_ = std::make_unique<detail::Temporary>(*temporary);
    path_ = temporary->path;
    // The temporary was made exclusively; opened without following a link, it is still it.
    const int fd = ::open(path_.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC);
    file_ = fd >= 0 ? ::fdopen(fd, "wb") : nullptr;
    if (!file_) {
        if (fd >= 0) ::close(fd);
        fail(fmt::format("cannot write {}: {}", path_.string(), std::strerror(errno)));
    }
}

OutputFile::~OutputFile() {
    if (file_) std::fclose(file_);
    if (!committed_ && temporary_) detail::discardTemporary(*temporary_);
}

bool OutputFile::fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
    return false;
}

bool OutputFile::write(const void* data, std::size_t bytes) {
    if (!ok()) return false;
    if (std::fwrite(data, 1, bytes, file_) != bytes) return fail(std::strerror(errno));
    return true;
}

bool OutputFile::writeAt(std::uint64_t offset, const void* data, std::size_t bytes) {
    if (!ok()) return false;
    const long end = std::ftell(file_);
    if (end < 0 || std::fseek(file_, long(offset), SEEK_SET) != 0)
        return fail(std::strerror(errno));
    if (std::fwrite(data, 1, bytes, file_) != bytes) return fail(std::strerror(errno));
    if (std::fseek(file_, end, SEEK_SET) != 0) return fail(std::strerror(errno));
    return true;
}

bool OutputFile::commit(std::string& error) {
    if (file_ && std::fclose(file_) != 0) fail(std::strerror(errno));
    file_ = nullptr;
    if (!ok()) {
        error = error_;
        if (temporary_) detail::discardTemporary(*temporary_);
        temporary_.reset();
        return false;
    }
    if (temporary_ && !detail::replaceWith(*temporary_, *resolved_, error)) {
        temporary_.reset();
        return false;
    }
    committed_ = true;
    return true;
}

}  // namespace anemone
