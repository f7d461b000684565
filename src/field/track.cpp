// Key-framed tracks. Smooth interpolation is a cubic Hermite spline whose tangents are the
// Catmull-Rom finite differences (p[k+1] - p[k-1]) / (t[k+1] - t[k-1]), which stays correct for
// unevenly spaced keys.
#include <anemone/track.hpp>

#include <algorithm>
#include <cmath>

namespace anemone {

template <class T>
Track<T>::Track(T constant) : keys_{Key<T>{0.0, constant}} {}

template <class T>
Track<T>::Track(std::vector<Key<T>> keys, Interpolation interpolation, Extrapolation extrapolation)
    : interpolation_(interpolation), extrapolation_(extrapolation) {
    // A key with a non-finite time cannot be placed; drop it rather than poison every lookup.
    std::erase_if(keys, [](const Key<T>& k) { return !std::isfinite(k.time); });
    std::stable_sort(keys.begin(), keys.end(),
                     [](const Key<T>& a, const Key<T>& b) { return a.time < b.time; });
    // Keys at the same time: the last one given wins (no zero-length interval survives).
    for (auto& key : keys) {
        if (!keys_.empty() && keys_.back().time == key.time) {
            keys_.back() = key;
        } else {
            keys_.push_back(key);
        }
    }
}

template <class T>
void Track<T>::set(T constant) {
    keys_.assign(1, Key<T>{0.0, constant});
}

template <class T>
double Track<T>::wrap(double time) const {
    if (extrapolation_ != Extrapolation::Loop || keys_.size() < 2) return time;
    const double first = keys_.front().time;
    const double period = keys_.back().time - first;
    double offset = std::fmod(time - first, period);
    if (offset < 0.0) offset += period;
    return first + offset;
}

template <class T>
std::size_t Track<T>::segmentAt(double time) const {
    // First key strictly after t, minus one; clamped so that k + 1 is a valid key.
    const auto after = std::upper_bound(keys_.begin(), keys_.end(), time,
                                        [](double t, const Key<T>& k) { return t < k.time; });
    const auto k = static_cast<std::size_t>(after - keys_.begin());
    return std::clamp<std::size_t>(k == 0 ? 0 : k - 1, 0, keys_.size() - 2);
}

template <class T>
T Track<T>::tangentAt(std::size_t k) const {
    const std::size_t n = keys_.size();
    const bool loop = extrapolation_ == Extrapolation::Loop && n >= 3;
    const double period = keys_.back().time - keys_.front().time;
    if (k > 0 && k + 1 < n) {
        return (keys_[k + 1].value - keys_[k - 1].value) / (keys_[k + 1].time - keys_[k - 1].time);
    }
    if (loop) {
        // The first and last keys are the same instant of the loop: their neighbours are key 1
        // and key n-2 of the previous period.
        const Key<T>& next = keys_[1];
        const Key<T>& prev = keys_[n - 2];
        return (next.value - prev.value) / (next.time - (prev.time - period));
    }
    // One-sided difference at a clamped end.
    if (k == 0) return (keys_[1].value - keys_[0].value) / (keys_[1].time - keys_[0].time);
    return (keys_[n - 1].value - keys_[n - 2].value) / (keys_[n - 1].time - keys_[n - 2].time);
}

template <class T>
T Track<T>::at(double time) const {
    if (keys_.empty()) return T{};
    if (keys_.size() == 1) return keys_.front().value;
    const double t = wrap(time);
    if (!(t > keys_.front().time)) return keys_.front().value;  // also catches NaN time
    if (t >= keys_.back().time) return keys_.back().value;
    const std::size_t k = segmentAt(t);
    const Key<T>& a = keys_[k];
    const Key<T>& b = keys_[k + 1];
    const double h = b.time - a.time;
    const double u = (t - a.time) / h;
    switch (interpolation_) {
        case Interpolation::Step:
            return a.value;
        case Interpolation::Linear:
            return a.value + (b.value - a.value) * u;
        case Interpolation::Smooth: {
            const double u2 = u * u, u3 = u2 * u;
            const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u;
            const double h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
            return a.value * h00 + tangentAt(k) * (h10 * h) + b.value * h01 +
                   tangentAt(k + 1) * (h11 * h);
        }
    }
    return a.value;
}

template <class T>
T Track<T>::derivativeAt(double time) const {
    if (keys_.size() < 2 || interpolation_ == Interpolation::Step) return T{};
    const double t = wrap(time);
    if (extrapolation_ == Extrapolation::Clamp &&
        (!(t > keys_.front().time) || t >= keys_.back().time)) {
        return T{};
    }
    const std::size_t k = segmentAt(std::clamp(t, keys_.front().time, keys_.back().time));
    const Key<T>& a = keys_[k];
    const Key<T>& b = keys_[k + 1];
    const double h = b.time - a.time;
    if (interpolation_ == Interpolation::Linear) return (b.value - a.value) / h;
    const double u = (t - a.time) / h;
    const double u2 = u * u;
    // d/dt of the Hermite basis: (1/h) d/du.
    const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1;
    const double d01 = -6 * u2 + 6 * u, d11 = 3 * u2 - 2 * u;
    return a.value * (d00 / h) + tangentAt(k) * d10 + b.value * (d01 / h) + tangentAt(k + 1) * d11;
}

template class Track<double>;
template class Track<Vec3>;

}  // namespace anemone
