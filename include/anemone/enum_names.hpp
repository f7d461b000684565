// Enumerators as they are spelled in scene files, on the command line and in the viewer.
//
// Each public enum has one constexpr `nameOf(E)` next to its declaration: a switch with no default
// under ANEMONE_EXHAUSTIVE_NAMES, which makes a missing case a compile error, so an enumerator
// cannot be added without its name. The enumerators of such an enum run from 0 without gaps
// (none is given a value), and nameOf returns "" for anything past the last; from that one
// switch, `enumerators<E>()`, `enumNames<E>()` and `parseName<E>()` below give the loader, the
// writer, the viewer and the CLI the same table.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

// Wraps a nameOf switch: -Wswitch (a case missing from a switch over an enum) is an error there,
// for GCC and clang alike, whatever the build's warning flags.
#define ANEMONE_EXHAUSTIVE_NAMES_BEGIN \
    _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic error \"-Wswitch\"")
#define ANEMONE_EXHAUSTIVE_NAMES_END _Pragma("GCC diagnostic pop")

namespace anemone {

/// How many enumerators E has: the first value from 0 that nameOf does not name.
template <class E>
constexpr std::size_t enumeratorCount() {
    std::size_t count = 0;
    while (!nameOf(static_cast<E>(count)).empty()) ++count;
    return count;
}

/// Every enumerator of E, in declaration order.
template <class E>
constexpr std::array<E, enumeratorCount<E>()> enumerators() {
    std::array<E, enumeratorCount<E>()> all{};
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<E>(i);
    return all;
}

/// Every enumerator's name, in declaration order.
template <class E>
constexpr std::array<std::string_view, enumeratorCount<E>()> enumNames() {
    std::array<std::string_view, enumeratorCount<E>()> names{};
    for (std::size_t i = 0; i < names.size(); ++i) names[i] = nameOf(static_cast<E>(i));
    return names;
}

/// The enumerator spelled `name`, or nothing.
template <class E>
constexpr std::optional<E> parseName(std::string_view name) {
    for (const E value : enumerators<E>()) {
        if (nameOf(value) == name) return value;
    }
    return std::nullopt;
}

/// Every enumerator's name as a std::string, for APIs that take owned strings (a reader's or a
/// command line's list of choices).
template <class E>
std::vector<std::string> enumNameStrings() {
    std::vector<std::string> names;
    for (const std::string_view name : enumNames<E>()) names.emplace_back(name);
    return names;
}

/// "a", "b" or "c": the names for a message that lists the choices.
template <class E>
std::string choiceList() {
    std::string out;
    const auto names = enumNames<E>();
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
        out += '"';
        out += names[i];
        out += '"';
    }
    return out;
}

}  // namespace anemone
