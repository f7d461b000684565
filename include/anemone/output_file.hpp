// A file written in full or not at all, for the library's streaming writers (run recordings,
// point caches): the bytes go to a temporary file beside the target, and commit() renames it onto
// the target, so a failed or interrupted write never leaves a partial file or loses an old one.
// The temporary is made exclusively under a random name (src/io/replace_file.hpp).
// A caller that stages its outputs itself (the command-line tool commits all of a run's outputs
// together) writes directly to its own temporary instead.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace anemone {
namespace detail {
struct OutputTarget;
struct Temporary;
}  // namespace detail

class OutputFile {
public:
    enum class Staging {
        Temporary,  ///< write beside the target, rename on commit()
        Direct,     ///< write the target itself (already a temporary the caller commits)
    };
    explicit OutputFile(std::filesystem::path target, Staging staging = Staging::Temporary);
    ~OutputFile();  ///< discards the temporary unless committed
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    /// False once anything failed; error() says what (the first failure).
    [[nodiscard]] bool ok() const { return error_.empty(); }
    [[nodiscard]] const std::string& error() const { return error_; }

    bool write(const void* data, std::size_t bytes);
    template <class T>
    bool writeValue(const T& value) {
        return write(&value, sizeof(T));
    }
    /// Overwrites bytes already written (a header's count, once known).
    bool writeAt(std::uint64_t offset, const void* data, std::size_t bytes);
    /// Records a failure (false); the file will not be committed.
    bool fail(std::string message);
    /// Closes the file and puts it on the target; false with the reason in `error` otherwise,
    /// and then the target is untouched.
    bool commit(std::string& error);

private:
    std::filesystem::path target_, path_;
    std::unique_ptr<detail::OutputTarget> resolved_;  ///< where commit() puts the bytes
    std::unique_ptr<detail::Temporary> temporary_;    ///< what this file created
    Staging staging_;
    std::FILE* file_ = nullptr;
    std::string error_;
    bool committed_ = false;
};

}  // namespace anemone
