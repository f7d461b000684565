// Typed, position-aware reading of a parsed TOML document (pbrt-v4 style): every value is read
// where it is used, with its default and its allowed range; every key that was asked for is
// remembered, so that keys nobody asked for can be reported as likely typos.
#pragma once

#include <anemone/scene.hpp>

#include <toml++/toml.h>

#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace anemone::detail {

/// Collects diagnostics for one file.
class DiagnosticSink {
public:
    DiagnosticSink(std::string file, std::vector<Diagnostic>& out)
        : file_(std::move(file)), out_(out) {}
    void error(const toml::source_region& where, std::string keyPath, std::string message);
    void warning(const toml::source_region& where, std::string keyPath, std::string message,
                 bool unknownKey = false);
    [[nodiscard]] const std::string& file() const { return file_; }
    [[nodiscard]] std::size_t errorCount() const { return errors_; }
    /// Diagnostics past the first kMaxShown are counted, not kept: a file of a million errors
    /// costs no more to report than one of a few hundred.
    static constexpr std::size_t kMaxShown = 200;
    [[nodiscard]] std::size_t droppedCount() const { return dropped_; }
    /// Whether a new diagnostic would only be counted: then a "did you mean" is not worth its
    /// search.
    [[nodiscard]] bool full() const { return out_.size() >= kMaxShown; }

private:
    void add(Diagnostic d);
    std::string file_;
    std::vector<Diagnostic>& out_;
    std::size_t errors_ = 0, dropped_ = 0;
};

/// The allowed values of a number, for checking and for the message that says what is allowed.
struct NumberRule {
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool minExclusive = false;
    const char* unit = "";  ///< e.g. "m", "s", "kg/m^3"

    static NumberRule positive(const char* unit) {
        return {0.0, std::numeric_limits<double>::infinity(), true, unit};
    }
    static NumberRule nonNegative(const char* unit) {
        return {0.0, std::numeric_limits<double>::infinity(), false, unit};
    }
    static NumberRule any(const char* unit) {
        return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                false, unit};
    }
    static NumberRule between(double lo, double hi, const char* unit, bool loExclusive = false) {
        return {lo, hi, loExclusive, unit};
    }
    /// A setting's range as anemone/settings.hpp states it.
    static NumberRule of(const SettingRange& range) {
        return {range.min, range.max, range.minExclusive, range.unit};
    }
    [[nodiscard]] std::string describe() const;
    [[nodiscard]] bool allows(double v) const;
};

/// Converts nodes to values, reporting what is wrong where. Each returns nullopt after reporting.
class ValueReader {
public:
    explicit ValueReader(DiagnosticSink& sink) : sink_(sink) {}
    std::optional<double> number(const toml::node& node, const std::string& path,
                                 const NumberRule& rule);
    std::optional<long long> integer(const toml::node& node, const std::string& path, long long min,
                                     long long max);
    /// An array of 3 numbers; `nonZero` rejects [0, 0, 0] (directions, axes).
    std::optional<Vec3> vec3(const toml::node& node, const std::string& path,
                             const NumberRule& rule, bool nonZero = false);
    std::optional<std::string> string(const toml::node& node, const std::string& path);
    /// One of `choices` (as written in the file); returns its index.
    std::optional<std::size_t> choice(const toml::node& node, const std::string& path,
                                      const std::vector<std::string>& choices);
    DiagnosticSink& sink() { return sink_; }

private:
    DiagnosticSink& sink_;
};

/// A table of the document. Asking for a key marks it as known; finish() warns about the rest.
class TableReader {
public:
    TableReader(ValueReader& values, const toml::table& table, std::string path);
    TableReader(const TableReader&) = delete;
    TableReader& operator=(const TableReader&) = delete;
    ~TableReader();

    /// The node under `key`, or nullptr; marks the key as known either way.
    const toml::node* find(std::string_view key);
    /// As find, but reports "missing required key" when absent.
    const toml::node* require(std::string_view key, std::string_view what);

    std::optional<double> number(std::string_view key, const NumberRule& rule);
    double number(std::string_view key, double fallback, const NumberRule& rule);
    std::optional<long long> integer(std::string_view key, long long fallback, long long min,
                                     long long max);
    std::optional<Vec3> vec3(std::string_view key, const NumberRule& rule, bool nonZero = false);
    std::optional<std::string> string(std::string_view key);
    std::optional<std::size_t> choice(std::string_view key,
                                      const std::vector<std::string>& choices);
    /// One of E's names (anemone/enum_names.hpp), or `fallback` when the key is absent or wrong
    /// (the error is reported).
    template <class E>
    E enumeration(std::string_view key, E fallback) {
        const auto index = choice(key, enumNameStrings<E>());
        return index ? static_cast<E>(*index) : fallback;
    }
    /// An integer setting in its range, or `fallback`.
    int count(std::string_view key, int fallback, const CountRange& range) {
        return static_cast<int>(integer(key, fallback, range.min, range.max).value_or(fallback));
    }

    [[nodiscard]] std::string pathOf(std::string_view key) const;
    [[nodiscard]] const std::string& path() const { return path_; }
    [[nodiscard]] const toml::table& table() const { return table_; }
    ValueReader& values() { return values_; }

    /// Treats every key of the table as known: after an error that makes the rest of the table
    /// unreadable (a misspelt kind), its keys are not reported again as unknown.
    void acceptAllKeys() { finished_ = true; }

    /// Warns (once) about every key that was never asked for, with a "did you mean".
    void finish();

private:
    ValueReader& values_;
    const toml::table& table_;
    std::string path_;
    std::vector<std::string> known_;
    bool finished_ = false;
};

/// "a string", "an integer", ... for messages.
[[nodiscard]] std::string describeType(const toml::node& node);

}  // namespace anemone::detail
