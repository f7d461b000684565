#include "scene_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "diagnostics.hpp"

namespace anemone::detail {
namespace {

Diagnostic makeDiagnostic(Diagnostic::Severity severity, const std::string& file,
                          const toml::source_region& where, std::string keyPath,
                          std::string message) {
    Diagnostic d;
    d.severity = severity;
    d.file = file;
    d.line = static_cast<int>(where.begin.line);
    d.column = static_cast<int>(where.begin.column);
    d.keyPath = std::move(keyPath);
    d.message = std::move(message);
    return d;
}

std::string formatNumber(double v) {
    return fmt::format("{:g}", v);
}

}  // namespace

void DiagnosticSink::add(Diagnostic d) {
    if (out_.size() < kMaxShown) {
        out_.push_back(std::move(d));
    } else {
        ++dropped_;
    }
}

void DiagnosticSink::error(const toml::source_region& where, std::string keyPath,
                           std::string message) {
    ++errors_;
    add(makeDiagnostic(Diagnostic::Severity::Error, file_, where, std::move(keyPath),
                       std::move(message)));
}

void DiagnosticSink::warning(const toml::source_region& where, std::string keyPath,
                             std::string message, bool unknownKey) {
    Diagnostic d = makeDiagnostic(Diagnostic::Severity::Warning, file_, where, std::move(keyPath),
                                  std::move(message));
    d.unknownKey = unknownKey;
    add(std::move(d));
}

std::string NumberRule::describe() const {
    const bool hasMin = std::isfinite(min), hasMax = std::isfinite(max);
    const std::string u = *unit ? fmt::format(" ({})", unit) : std::string();
    if (hasMin && hasMax) {
        return fmt::format("a number {} {} and <= {}{}",
                           minExclusive ? ">" : ">=", formatNumber(min), formatNumber(max), u);
    }
    if (hasMin)
        return fmt::format("a number {} {}{}", minExclusive ? ">" : ">=", formatNumber(min), u);
    if (hasMax) return fmt::format("a number <= {}{}", formatNumber(max), u);
    return fmt::format("a finite number{}", u);
}

bool NumberRule::allows(double v) const {
    if (!std::isfinite(v)) return false;
    if (minExclusive ? !(v > min) : !(v >= min)) return false;
    return v <= max;
}

std::string describeType(const toml::node& node) {
    switch (node.type()) {
        case toml::node_type::table:
            return "a table";
        case toml::node_type::array:
            return "an array";
        case toml::node_type::string:
            return fmt::format("the string \"{}\"", *node.value<std::string>());
        case toml::node_type::integer:
            return "an integer";
        case toml::node_type::floating_point:
            return "a number";
        case toml::node_type::boolean:
            return "a boolean";
        case toml::node_type::date:
            return "a date";
        case toml::node_type::time:
            return "a time";
        case toml::node_type::date_time:
            return "a date-time";
        default:
            return "nothing";
    }
}

std::optional<double> ValueReader::number(const toml::node& node, const std::string& path,
                                          const NumberRule& rule) {
    double v = 0.0;
    if (const auto* i = node.as_integer()) {
        v = static_cast<double>(i->get());
    } else if (const auto* f = node.as_floating_point()) {
        v = f->get();
    } else {
        sink_.error(node.source(), path,
                    fmt::format("expected {}, got {}", rule.describe(), describeType(node)));
        return std::nullopt;
    }
    if (!std::isfinite(v)) {
        sink_.error(
            node.source(), path,
            fmt::format("{} is not allowed; expected {}", formatNumber(v), rule.describe()));
        return std::nullopt;
    }
    if (!rule.allows(v)) {
        sink_.error(
            node.source(), path,
            fmt::format("{} is out of range; expected {}", formatNumber(v), rule.describe()));
        return std::nullopt;
    }
    return v;
}

std::optional<long long> ValueReader::integer(const toml::node& node, const std::string& path,
                                              long long min, long long max) {
    const auto* i = node.as_integer();
    if (i == nullptr) {
        sink_.error(
            node.source(), path,
            fmt::format("expected an integer from {} to {}, got {}", min, max, describeType(node)));
        return std::nullopt;
    }
    const long long v = i->get();
    if (v < min || v > max) {
        sink_.error(
            node.source(), path,
            fmt::format("{} is out of range; expected an integer from {} to {}", v, min, max));
        return std::nullopt;
    }
    return v;
}

std::optional<Vec3> ValueReader::vec3(const toml::node& node, const std::string& path,
                                      const NumberRule& rule, bool nonZero) {
    const auto* a = node.as_array();
    if (a == nullptr || a->size() != 3) {
        sink_.error(node.source(), path,
                    fmt::format("expected an array of 3 numbers [x, y, z]{}, got {}",
                                *rule.unit ? fmt::format(" ({})", rule.unit) : "",
                                a ? fmt::format("an array of {}", a->size()) : describeType(node)));
        return std::nullopt;
    }
    Vec3 v;
    for (std::size_t k = 0; k < 3; ++k) {
        const auto c = number(*a->get(k), fmt::format("{}[{}]", path, k), rule);
        if (!c) return std::nullopt;
        v[static_cast<glm::length_t>(k)] = *c;
    }
    if (nonZero && v == Vec3{0, 0, 0}) {
        sink_.error(node.source(), path, "must not be [0, 0, 0]: a direction needs a length");
        return std::nullopt;
    }
    return v;
}

std::optional<std::string> ValueReader::string(const toml::node& node, const std::string& path) {
    if (const auto* s = node.as_string()) return s->get();
    sink_.error(node.source(), path, fmt::format("expected a string, got {}", describeType(node)));
    return std::nullopt;
}

std::optional<std::size_t> ValueReader::choice(const toml::node& node, const std::string& path,
                                               const std::vector<std::string>& choices) {
    std::string allowed;
    for (const std::string& c : choices) allowed += (allowed.empty() ? "\"" : ", \"") + c + "\"";
    const auto* s = node.as_string();
    if (s == nullptr) {
        sink_.error(node.source(), path,
                    fmt::format("expected one of {}, got {}", allowed, describeType(node)));
        return std::nullopt;
    }
    const auto it = std::find(choices.begin(), choices.end(), s->get());
    if (it != choices.end()) return static_cast<std::size_t>(it - choices.begin());
    const std::string guess = sink_.full() ? "" : closestName(s->get(), choices);
    sink_.error(node.source(), path,
                fmt::format("\"{}\" is not allowed; expected one of {}{}", s->get(), allowed,
                            guess.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", guess)));
    return std::nullopt;
}

TableReader::TableReader(ValueReader& values, const toml::table& table, std::string path)
    : values_(values), table_(table), path_(std::move(path)) {}

TableReader::~TableReader() {
    finish();
}

std::string TableReader::pathOf(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
}

const toml::node* TableReader::find(std::string_view key) {
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
    return table_.get(key);
}

const toml::node* TableReader::require(std::string_view key, std::string_view what) {
    const toml::node* node = find(key);
    if (node == nullptr) {
        values_.sink().error(table_.source(), pathOf(key),
                             fmt::format("missing required key '{}' ({})", key, what));
    }
    return node;
}

std::optional<double> TableReader::number(std::string_view key, const NumberRule& rule) {
    const toml::node* node = find(key);
    if (node == nullptr) return std::nullopt;
    return values_.number(*node, pathOf(key), rule);
}

double TableReader::number(std::string_view key, double fallback, const NumberRule& rule) {
    return number(key, rule).value_or(fallback);
}

std::optional<long long> TableReader::integer(std::string_view key, long long fallback,
                                              long long min, long long max) {
    const toml::node* node = find(key);
    if (node == nullptr) return fallback;
    return values_.integer(*node, pathOf(key), min, max);
}

std::optional<Vec3> TableReader::vec3(std::string_view key, const NumberRule& rule, bool nonZero) {
    const toml::node* node = find(key);
    if (node == nullptr) return std::nullopt;
    return values_.vec3(*node, pathOf(key), rule, nonZero);
}

std::optional<std::string> TableReader::string(std::string_view key) {
    const toml::node* node = find(key);
    if (node == nullptr) return std::nullopt;
    return values_.string(*node, pathOf(key));
}

std::optional<std::size_t> TableReader::choice(std::string_view key,
                                               const std::vector<std::string>& choices) {
    const toml::node* node = find(key);
    if (node == nullptr) return std::nullopt;
    return values_.choice(*node, pathOf(key), choices);
}

void TableReader::finish() {
    if (finished_) return;
    finished_ = true;
    for (const auto& [key, node] : table_) {
        const std::string name(key.str());
        if (std::find(known_.begin(), known_.end(), name) != known_.end()) continue;
        const std::string guess = values_.sink().full() ? "" : closestName(name, known_);
        values_.sink().warning(
            key.source().begin.line > 0 ? key.source() : node.source(), pathOf(name),
            guess.empty() ? "unknown key (ignored)"
                          : fmt::format("unknown key (ignored); did you mean '{}'?", guess),
            true);
    }
}

}  // namespace anemone::detail
