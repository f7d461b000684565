// Files written in full or not at all (anemone/output_file.hpp), on src/io/replace_file.hpp.
#include <anemone/output_file.hpp>

#include <fmt/format.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <utility>

#include "../io/replace_file.hpp"

namespace anemone {

OutputFile::OutputFile(std::filesystem::path target, Staging staging)
    : target_(std::move(target)), staging_(staging) {
    if (staging_ == Staging::Temporary) {
        static std::atomic<unsigned> files{0};  // two writers of one target get two temporaries
        path_ = detail::temporaryBeside(target_, fmt::format(".{}", files++));
    } else {
        path_ = target_;
    }
    file_ = std::fopen(path_.c_str(), "wb");
    if (!file_) fail(fmt::format("cannot write {}: {}", path_.string(), std::strerror(errno)));
}

OutputFile::~OutputFile() {
    if (file_) std::fclose(file_);
    if (!committed_ && staging_ == Staging::Temporary) detail::discardTemporary(path_);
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
        if (staging_ == Staging::Temporary) detail::discardTemporary(path_);
        return false;
    }
    if (staging_ == Staging::Temporary && !detail::replaceWith(path_, target_, error)) return false;
    committed_ = true;
    return true;
}

}  // namespace anemone
