// Signal processing of common/: Butterworth low-pass design as second-order sections,
// causal and zero-phase SOS filtering, block-wise zero-phase filtering in bounded memory,
// decimation and numerical differentiation. Scalar-generic: double, float and the
// fixed-point types of fixed.hpp. No heap, no exceptions; buffers are the caller's.
//
// Reference semantics are scipy's (docs/dsp.md has the details and the error bounds):
//   butter_lowpass_sos<double>(N, fc, fs)  == scipy.signal.butter(N, fc, fs=fs, output='sos')
//   sosfilt(sos, x, y, zi)                 == scipy.signal.sosfilt (direct form II transposed)
//   sosfilt_zi(sos)                        == scipy.signal.sosfilt_zi
//   sosfiltfilt(sos, x, y)                 == scipy.signal.sosfiltfilt (padtype='odd',
//                                             default padlen 3 * ntaps)
//   gradient(x, dt, y, edge_order)         == numpy.gradient(x, dt, edge_order=...)
//
// Fixed point: coefficients are stored in Q2.29 (`Fixed<29>`) and the filter state and the
// signal between sections in 64-bit Q31.32, so the only rounding to the signal's own
// format happens at a filter's input and output. scipy's layout puts the whole gain
// (~1e-6 for 6th order at 3 Hz / 100 Hz) into the first section, which Q29 would resolve to
// only ~0.3 %; for fixed point the gain is therefore redistributed so that every section
// has unit DC gain (exactly the same transfer function).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "kinelog/fixed.hpp"
#include "kinelog/result.hpp"

namespace kinelog::dsp {

/// Largest number of second-order sections of one filter (Butterworth order up to 24).
inline constexpr std::size_t kMaxSections = 12;
inline constexpr int kMaxButterworthOrder = static_cast<int>(2 * kMaxSections);
/// Largest pad length sosfiltfilt accepts (the default for kMaxSections is 3*(2*12+1)).
inline constexpr std::size_t kMaxPadLength = 3 * (2 * kMaxSections + 1);

// ---------------------------------------------------------------------------------
// Arithmetic of a filter per scalar type.

template <class T>
struct FilterArith {
    static_assert(std::is_floating_point_v<T>, "FilterArith: double, float or Fixed<F>");
    using coeff = T;  // a filter coefficient
    using state = T;  // a state variable and the signal between sections
    static constexpr state widen(T x) { return x; }
    static constexpr T narrow(state s) { return s; }
    static constexpr state mul(coeff c, state s) { return c * s; }
    static constexpr state scale(state s, T x) { return s * x; }
    static constexpr coeff coeff_from(double v) { return static_cast<T>(v); }
    static constexpr state state_from(double v) { return static_cast<T>(v); }
    static constexpr double to_double(T v) { return static_cast<double>(v); }
    static constexpr double coeff_to_double(coeff v) { return static_cast<double>(v); }
    static constexpr double state_to_double(state v) { return static_cast<double>(v); }
};

namespace detail {
/// round(a * b / 2^s) for |a| < 2^62, |b| < 2^31, 1 <= s <= 32, without 128-bit
/// integers (the Cortex-M4 has none): a is split into its high and low 32 bits.
constexpr std::int64_t mul_shift(std::int64_t a, std::int32_t b, int s) {
    const std::int64_t hi = a >> 32;  // arithmetic: a = hi * 2^32 + lo
    const std::int64_t lo = static_cast<std::int64_t>(static_cast<std::uint64_t>(a) & 0xFFFFFFFFu);
    const std::int64_t lo_part = (lo * b + (std::int64_t{1} << (s - 1))) >> s;
    return hi * b * (std::int64_t{1} << (32 - s)) + lo_part;
}
}  // namespace detail

template <int F>
struct FilterArith<Fixed<F>> {
    static constexpr int kCoeffBits = 29;  // Q2.29: range +-4, resolution 1.9e-9
    static constexpr int kStateBits = 32;  // Q31.32 in int64
    using coeff = Fixed<kCoeffBits>;
    using state = std::int64_t;
    static constexpr state widen(Fixed<F> x) {
        return std::int64_t{x.raw()} * (std::int64_t{1} << (kStateBits - F));
    }
    static constexpr Fixed<F> narrow(state s) {
        return Fixed<F>::from_raw(Fixed<F>::saturate(Fixed<F>::round_shift(s, kStateBits - F)));
    }
    static constexpr state mul(coeff c, state s) {
        return detail::mul_shift(s, c.raw(), kCoeffBits);
    }
    static constexpr state scale(state s, Fixed<F> x) { return detail::mul_shift(s, x.raw(), F); }
    static constexpr coeff coeff_from(double v) { return coeff(v); }
    static state state_from(double v) {
        const double scaled = v * static_cast<double>(std::int64_t{1} << kStateBits);
        return static_cast<state>(scaled >= 0.0 ? scaled + 0.5 : scaled - 0.5);
    }
    static constexpr double to_double(Fixed<F> v) { return v.to_double(); }
    static constexpr double coeff_to_double(coeff v) { return v.to_double(); }
    static double state_to_double(state v) {
        return static_cast<double>(v) / static_cast<double>(std::int64_t{1} << kStateBits);
    }
};

// ---------------------------------------------------------------------------------
// Second-order sections.

/// One section: H(z) = (b0 + b1 z^-1 + b2 z^-2) / (a0 + a1 z^-1 + a2 z^-2), a0 = 1.
template <class C>
struct Section {
    C b[3];
    C a[3];
};

/// A cascade of sections in scipy's row order (row 0 is applied first).
template <class T>
struct Sos {
    using coeff = typename FilterArith<T>::coeff;
    std::array<Section<coeff>, kMaxSections> sections{};
    std::size_t count = 0;

    constexpr std::span<const Section<coeff>> view() const { return {sections.data(), count}; }
    /// scipy's ntaps rule for sosfiltfilt's default pad length: 2 * n + 1 less the
    /// number of sections that are first order in both b and a.
    std::size_t ntaps() const;
    std::size_t default_padlen() const { return 3 * ntaps(); }
};

/// Steady-state initial conditions (scipy.signal.sosfilt_zi): the state for which a
/// constant input of 1 gives a constant output from the first sample on.
template <class T>
struct SosState {
    using state = typename FilterArith<T>::state;
    std::array<std::array<state, 2>, kMaxSections> z{};
};

/// Butterworth low-pass of order `order` (1..kMaxButterworthOrder) and cut-off `fc_hz`
/// (0 < fc < fs/2), in double exactly as scipy.signal.butter(order, fc, fs=fs,
/// output='sos') designs it: analog prototype, pre-warped bilinear transform, and
/// zpk2sos's 'nearest' pairing and ordering (poles nearest the unit circle last), gain in
/// the first section.
Result<Sos<double>> butter_lowpass_sos_double(int order, double fc_hz, double fs_hz);

/// Converts double sections to another scalar type. For fixed point the gain is first
/// redistributed so that every section has unit DC gain (see the header comment);
/// float and double keep scipy's layout.
template <class T>
Sos<T> convert_sos(const Sos<double>& sos);

/// The filter design for scalar type T (double: scipy's; others: convert_sos).
template <class T>
Result<Sos<T>> butter_lowpass_sos(int order, double fc_hz, double fs_hz) {
    Result<Sos<double>> d = butter_lowpass_sos_double(order, fc_hz, fs_hz);
    if (!d.ok()) return Err{d.error()};
    if constexpr (std::is_same_v<T, double>) {
        return d;
    } else {
        return convert_sos<T>(*d);
    }
}

/// The sections of any type as double (for design-time computations).
template <class T>
Sos<double> sos_as_double(const Sos<T>& sos) {
    Sos<double> d;
    d.count = sos.count;
    for (std::size_t i = 0; i < sos.count; ++i)
        for (int k = 0; k < 3; ++k) {
            d.sections[i].b[k] = FilterArith<T>::coeff_to_double(sos.sections[i].b[k]);
            d.sections[i].a[k] = FilterArith<T>::coeff_to_double(sos.sections[i].a[k]);
        }
    return d;
}

/// sosfilt_zi computed in double from the (possibly quantised) coefficients.
void sosfilt_zi_double(const Sos<double>& sos, std::array<std::array<double, 2>, kMaxSections>& zi);

template <class T>
SosState<T> sosfilt_zi(const Sos<T>& sos) {
    std::array<std::array<double, 2>, kMaxSections> zi{};
    sosfilt_zi_double(sos_as_double(sos), zi);
    SosState<T> s;
    for (std::size_t i = 0; i < sos.count; ++i)
        for (int k = 0; k < 2; ++k)
            s.z[i][static_cast<std::size_t>(k)] =
                FilterArith<T>::state_from(zi[i][static_cast<std::size_t>(k)]);
    return s;
}

/// Number of samples after which the zero-input response of the cascade started from
/// any state of magnitude <= 1 stays below `tolerance` (at most `limit`; returns `limit`
/// if it does not decay by then). Used to size the warm-up of block-wise filtering.
std::size_t transient_length(const Sos<double>& sos, double tolerance, std::size_t limit);

// ---------------------------------------------------------------------------------
// Causal filtering.

/// A causal SOS filter (direct form II transposed, as scipy.signal.sosfilt), one
/// sample at a time: the firmware's live filter. Holds a copy of the sections.
template <class T>
class SosFilter {
  public:
    using Arith = FilterArith<T>;
    using state = typename Arith::state;

    SosFilter() = default;
    explicit SosFilter(const Sos<T>& sos) : sos_(sos) {}

    /// Zero state.
    void reset() { z_ = {}; }
    /// The steady state of a constant input x0 (scipy: zi = sosfilt_zi(sos) * x0).
    void reset_steady(const SosState<T>& zi, T x0) {
        for (std::size_t i = 0; i < sos_.count; ++i)
            for (std::size_t k = 0; k < 2; ++k) z_.z[i][k] = Arith::scale(zi.z[i][k], x0);
    }
    void set_state(const SosState<T>& s) { z_ = s; }
    const SosState<T>& state_vars() const { return z_; }
    const Sos<T>& sos() const { return sos_; }

    T process(T x) {
        state v = Arith::widen(x);
        for (std::size_t i = 0; i < sos_.count; ++i) {
            const auto& s = sos_.sections[i];
            auto& z = z_.z[i];
            const state y = Arith::mul(s.b[0], v) + z[0];
            z[0] = Arith::mul(s.b[1], v) - Arith::mul(s.a[1], y) + z[1];
            z[1] = Arith::mul(s.b[2], v) - Arith::mul(s.a[2], y);
            v = y;
        }
        return Arith::narrow(v);
    }
    /// Filters a block; `out` may be `in`. Sizes must match (extra samples are ignored).
    void process(std::span<const T> in, std::span<T> out) {
        const std::size_t n = in.size() < out.size() ? in.size() : out.size();
        run<false>(in.data(), out.data(), n);
    }
    /// Filters data[n-1], data[n-2], ..., data[0] in that order, in place (the backward
    /// pass of zero-phase filtering).
    void process_reversed(std::span<T> data) { run<true>(data.data(), data.data(), data.size()); }

  private:
    /// Same arithmetic as process(x), on local copies of sections and state: a store to
    /// out[i] may alias members of the same type, which would force the compiler to
    /// reload the state after every sample.
    template <bool Reverse>
    void run(const T* in, T* out, std::size_t n) {
        const std::size_t count = sos_.count;
        Section<typename Arith::coeff> sec[kMaxSections];
        state z[kMaxSections][2];
        for (std::size_t k = 0; k < count; ++k) {
            sec[k] = sos_.sections[k];
            z[k][0] = z_.z[k][0];
            z[k][1] = z_.z[k][1];
        }
        for (std::size_t j = 0; j < n; ++j) {
            const std::size_t i = Reverse ? n - 1 - j : j;
            state v = Arith::widen(in[i]);
            for (std::size_t k = 0; k < count; ++k) {
                const state y = Arith::mul(sec[k].b[0], v) + z[k][0];
                z[k][0] = Arith::mul(sec[k].b[1], v) - Arith::mul(sec[k].a[1], y) + z[k][1];
                z[k][1] = Arith::mul(sec[k].b[2], v) - Arith::mul(sec[k].a[2], y);
                v = y;
            }
            out[i] = Arith::narrow(v);
        }
        for (std::size_t k = 0; k < count; ++k) {
            z_.z[k][0] = z[k][0];
            z_.z[k][1] = z[k][1];
        }
    }

    Sos<T> sos_{};
    SosState<T> z_{};
};

/// scipy.signal.sosfilt over a block from zero state (or from `zi`, if given).
template <class T>
Status sosfilt(const Sos<T>& sos, std::span<const std::type_identity_t<T>> in,
               std::span<std::type_identity_t<T>> out, const SosState<T>* zi = nullptr) {
    if (out.size() != in.size()) return Errc::invalid_argument;
    SosFilter<T> f(sos);
    if (zi != nullptr) f.set_state(*zi);
    f.process(in, out);
    return {};
}

// ---------------------------------------------------------------------------------
// Zero-phase filtering.

/// scipy.signal.sosfiltfilt(sos, in, padtype='odd', padlen=padlen): forward and backward
/// passes with steady-state initial conditions over the odd extension of the signal.
/// `padlen` < 0 selects scipy's default (3 * ntaps). Requires in.size() > padlen and
/// padlen <= kMaxPadLength; `out` may be `in`. Memory: a stack buffer of kMaxPadLength.
/// T is taken from `sos`, so vectors and arrays convert:  sosfiltfilt(*sos, x, y).
template <class T>
Status sosfiltfilt(const Sos<T>& sos, std::span<const std::type_identity_t<T>> in,
                   std::span<std::type_identity_t<T>> out, long padlen = -1) {
    if (out.size() != in.size() || sos.count == 0) return Errc::invalid_argument;
    const std::size_t edge = padlen < 0 ? sos.default_padlen() : static_cast<std::size_t>(padlen);
    const std::size_t n = in.size();
    if (edge > kMaxPadLength) return Errc::out_of_range;
    if (n <= edge) return Errc::invalid_argument;  // scipy: "must be greater than padlen"
    if (n == 0) return Errc::invalid_argument;
    const SosState<T> zi = sosfilt_zi(sos);
    const T x_first = in[0];
    const T x_last = in[n - 1];
    // The tail extension 2*x[n-1] - x[n-2-j] is taken before `out` (maybe `in`) is written.
    std::array<T, kMaxPadLength> tail{};
    for (std::size_t j = 0; j < edge; ++j) tail[j] = x_last * 2 - in[n - 2 - j];
    SosFilter<T> f(sos);
    // Forward pass: head extension 2*x[0] - x[edge-j] (only the state matters: its
    // outputs are cut off after the backward pass), the signal, the tail extension.
    if (edge > 0) {
        const T ext0 = x_first * 2 - in[edge];
        f.reset_steady(zi, ext0);
#ifndef KINELOG_MUTANT_SOSFILTFILT_EVEN
        for (std::size_t j = 0; j < edge; ++j) (void)f.process(x_first * 2 - in[edge - j]);
#else  // mutation check only (docs/testing.md): an even head extension instead of odd
        for (std::size_t j = 0; j < edge; ++j) (void)f.process(in[edge - j]);
#endif
    } else {
        f.reset_steady(zi, x_first);
    }
    f.process(in, out);
    for (std::size_t j = 0; j < edge; ++j) tail[j] = f.process(tail[j]);
    // Backward pass from the end of the extension with steady state for its last value.
    const T y_last = edge > 0 ? tail[edge - 1] : out[n - 1];
    f.reset_steady(zi, y_last);
    f.process_reversed(std::span<T>(tail.data(), edge));  // outputs cut off; state needed
    f.process_reversed(out);
    return {};
}

/// Zero-phase filtering of a signal of any length in bounded memory, equal to
/// sosfiltfilt of the whole signal within the warm-up tolerance (docs/dsp.md).
///
/// The forward pass runs as a stream. Its output is kept for the current block plus
/// `warmup` samples; the backward pass for a block starts `warmup` samples after the
/// block's end from the steady state of the sample there, and by the time it reaches the
/// block the error of that starting state has decayed below the tolerance the warm-up
/// was sized for (transient_length). The last block, which includes the real end of the
/// signal, is filtered exactly as sosfiltfilt does. Output is delivered in order, one
/// block at a time, to a sink called with std::span<const T>.
template <class T>
class BlockFiltfilt {
  public:
    /// Workspace elements needed for a block size and warm-up.
    static std::size_t workspace_size(const Sos<T>& sos, std::size_t block, std::size_t warmup) {
        const std::size_t edge = sos.default_padlen();
        return 2 * (edge + 1) + block + warmup + edge;
    }
    /// Warm-up for a relative tolerance, from the filter's transient decay.
    static std::size_t warmup_for(const Sos<T>& sos, double tolerance = 1e-13) {
        return transient_length(sos_as_double(sos), tolerance, 1u << 22);
    }

    /// `workspace` must hold workspace_size(sos, block, warmup) elements and outlive
    /// the filter; block >= 1.
    BlockFiltfilt(const Sos<T>& sos, std::span<T> workspace, std::size_t block, std::size_t warmup)
        : filter_(sos),
          zi_(sosfilt_zi(sos)),
          edge_(sos.default_padlen()),
          block_(block),
          warmup_(warmup) {
        const std::size_t need = workspace_size(sos, block, warmup);
        valid_ = block >= 1 && workspace.size() >= need && sos.count > 0 && edge_ <= kMaxPadLength;
        if (valid_) {
            head_ = workspace.subspan(0, edge_ + 1);
            ring_ = workspace.subspan(edge_ + 1, edge_ + 1);
            y_ = workspace.subspan(2 * (edge_ + 1), block + warmup + edge_);
        }
    }

    bool valid() const { return valid_; }
    std::size_t samples_in() const { return n_in_; }

    /// Feeds input; calls sink(std::span<const T>) for every completed output block.
    template <class Sink>
    void push(std::span<const T> in, Sink&& sink) {
        if (!valid_) return;
        for (const T x : in) {
            ring_[n_in_ % ring_.size()] = x;
            if (n_in_ < head_.size()) {
                head_[n_in_] = x;
                ++n_in_;
                if (n_in_ == head_.size()) start_forward(sink);
                continue;
            }
            ++n_in_;
            append(filter_.process(x), sink);
        }
    }

    /// Ends the signal: filters the tail exactly and delivers the remaining output.
    /// Fails (and delivers nothing more) if the signal is not longer than the pad length.
    template <class Sink>
    Status finish(Sink&& sink) {
        if (!valid_) return Errc::invalid_argument;
        if (n_in_ <= edge_) return Errc::invalid_argument;
        if (edge_ == 0 && n_in_ == 0) return Errc::invalid_argument;
        const T x_last = ring_[(n_in_ - 1) % ring_.size()];
        for (std::size_t j = 0; j < edge_; ++j) {
            const T x_prev = ring_[(n_in_ - 2 - j) % ring_.size()];
            y_[fill_++] = filter_.process(x_last * 2 - x_prev);
        }
        backward(fill_, fill_ - edge_);
        sink(std::span<const T>(y_.data(), fill_ - edge_));
        fill_ = 0;
        return {};
    }

  private:
    template <class Sink>
    void start_forward(Sink& sink) {
        const T x0 = head_[0];
        if (edge_ > 0) {
            filter_.reset_steady(zi_, x0 * 2 - head_[edge_]);
            for (std::size_t j = 0; j < edge_; ++j)
                (void)filter_.process(x0 * 2 - head_[edge_ - j]);
        } else {
            filter_.reset_steady(zi_, x0);
        }
        for (std::size_t i = 0; i < head_.size(); ++i) append(filter_.process(head_[i]), sink);
    }

    template <class Sink>
    void append(T y, Sink& sink) {
        y_[fill_++] = y;
        if (fill_ == block_ + warmup_) {
            backward(fill_, block_);
            sink(std::span<const T>(y_.data(), block_));
            for (std::size_t i = block_; i < fill_; ++i) y_[i - block_] = y_[i];
            fill_ -= block_;
        }
    }

    /// Backward pass over y_[0..end) from the steady state of y_[end-1]. Results replace
    /// y_[0..keep) only: beyond `keep` the forward output is still needed by the next
    /// block (there the backward pass is warm-up).
    void backward(std::size_t end, std::size_t keep) {
        SosFilter<T> b(filter_.sos());
        b.reset_steady(zi_, y_[end - 1]);
        // The warm-up part runs on a copy so that the forward output there survives.
        for (std::size_t i = end; i-- > keep;) (void)b.process(y_[i]);
        b.process_reversed(y_.first(keep));
    }

    SosFilter<T> filter_;
    SosState<T> zi_;
    std::size_t edge_;
    std::size_t block_;
    std::size_t warmup_;
    bool valid_ = false;
    std::span<T> head_{};
    std::span<T> ring_{};
    std::span<T> y_{};
    std::size_t n_in_ = 0;
    std::size_t fill_ = 0;
};

// ---------------------------------------------------------------------------------
// Decimation.

/// Keeps every `factor`-th sample starting at `phase` (in[phase], in[phase+factor], ...).
/// The signal must already be band-limited below the new Nyquist frequency (the paper
/// low-passes at 3 Hz before going from 100 Hz to 50 Hz). Returns the number written,
/// or an error if factor is 0, phase >= factor, or `out` is too small.
template <class T>
Result<std::size_t> downsample(std::span<const T> in, std::size_t factor, std::span<T> out,
                               std::size_t phase = 0) {
    if (factor == 0 || phase >= factor) return Err{Errc::invalid_argument};
    const std::size_t n = in.size() > phase ? (in.size() - phase + factor - 1) / factor : 0;
    if (out.size() < n) return Err{Errc::buffer_too_small};
    for (std::size_t i = 0; i < n; ++i) out[i] = in[phase + i * factor];
    return n;
}

/// Causal decimator for live use: anti-alias SOS filter, then every factor-th output.
template <class T>
class Decimator {
  public:
    Decimator(const Sos<T>& anti_alias, std::size_t factor)
        : filter_(anti_alias), factor_(factor == 0 ? 1 : factor) {}
    /// Feeds one sample; returns true and sets `out` when an output sample is due.
    bool push(T x, T& out) {
        const T y = filter_.process(x);
        const bool due = count_ == 0;
        if (due) out = y;
        count_ = (count_ + 1) % factor_;
        return due;
    }
    void reset() {
        filter_.reset();
        count_ = 0;
    }
    SosFilter<T>& filter() { return filter_; }

  private:
    SosFilter<T> filter_;
    std::size_t factor_;
    std::size_t count_ = 0;
};

// ---------------------------------------------------------------------------------
// Numerical differentiation (the optical side: velocities and accelerations from
// marker angles).

/// numpy.gradient(x, dt, edge_order=1 or 2): central differences inside, one-sided
/// first- or second-order differences at the ends. Requires x.size() >= edge_order + 1,
/// out.size() == x.size(), out not aliasing x, dt > 0.
///
/// The spacing is a double and the differences are multiplied by factors such as
/// 1/(2 dt): in fixed point 0.01 s is not representable (Q16 rounds it by 5.5e-4
/// relative) while 50 or 2500 are exact.
template <class T>
Status gradient(std::span<const T> x, double dt, std::span<T> out, int edge_order = 1) {
    const std::size_t n = x.size();
    if (out.size() != n || (edge_order != 1 && edge_order != 2)) return Errc::invalid_argument;
    if (n < static_cast<std::size_t>(edge_order) + 1) return Errc::invalid_argument;
    if (!(dt > 0.0) || !std::isfinite(dt)) return Errc::invalid_argument;
    const T half_rate = static_cast<T>(0.5 / dt);
    for (std::size_t i = 1; i + 1 < n; ++i) out[i] = (x[i + 1] - x[i - 1]) * half_rate;
    if (edge_order == 1) {
        const T rate = static_cast<T>(1.0 / dt);
        out[0] = (x[1] - x[0]) * rate;
        out[n - 1] = (x[n - 1] - x[n - 2]) * rate;
    } else {
        // numpy: a*f0 + b*f1 + c*f2 with a=-1.5/dx, b=2/dx, c=-0.5/dx (and mirrored).
        const T c15 = static_cast<T>(1.5 / dt), c2 = static_cast<T>(2.0 / dt);
        out[0] = -c15 * x[0] + c2 * x[1] - half_rate * x[2];
        out[n - 1] = half_rate * x[n - 3] - c2 * x[n - 2] + c15 * x[n - 1];
    }
    return {};
}

/// Second derivative by the three-point central difference (x[i+1] - 2 x[i] + x[i-1]) /
/// dt^2 inside and the second-order one-sided (2 x0 - 5 x1 + 4 x2 - x3) / dt^2 at the
/// ends. Requires x.size() >= 4, out.size() == x.size(), out not aliasing x, dt > 0.
template <class T>
Status second_derivative(std::span<const T> x, double dt, std::span<T> out) {
    const std::size_t n = x.size();
    if (out.size() != n || n < 4 || !(dt > 0.0) || !std::isfinite(dt))
        return Errc::invalid_argument;
    const T rate2 = static_cast<T>(1.0 / (dt * dt));
    for (std::size_t i = 1; i + 1 < n; ++i) out[i] = (x[i + 1] - x[i] * 2 + x[i - 1]) * rate2;
    out[0] = (x[0] * 2 - x[1] * 5 + x[2] * 4 - x[3]) * rate2;
    out[n - 1] = (x[n - 1] * 2 - x[n - 2] * 5 + x[n - 3] * 4 - x[n - 4]) * rate2;
    return {};
}

// ---------------------------------------------------------------------------------

template <class T>
std::size_t Sos<T>::ntaps() const {
    std::size_t b2_zero = 0, a2_zero = 0;
    for (std::size_t i = 0; i < count; ++i) {
        // Exact zero test (scipy's `== 0`), written without == on floating point.
        const double b2 = FilterArith<T>::coeff_to_double(sections[i].b[2]);
        const double a2 = FilterArith<T>::coeff_to_double(sections[i].a[2]);
        if (!(b2 < 0.0) && !(b2 > 0.0)) ++b2_zero;
        if (!(a2 < 0.0) && !(a2 > 0.0)) ++a2_zero;
    }
    return 2 * count + 1 - (b2_zero < a2_zero ? b2_zero : a2_zero);
}

template <class T>
Sos<T> convert_sos(const Sos<double>& sos) {
    using A = FilterArith<T>;
    Sos<T> out;
    out.count = sos.count;
    if constexpr (is_fixed_v<T>) {
        // Unit DC gain per section; the remaining overall factor (1 for a low-pass,
        // up to rounding) goes into the first section.
        double total = 1.0;
        for (std::size_t i = 0; i < sos.count; ++i) {
            const auto& s = sos.sections[i];
            total *= (s.b[0] + s.b[1] + s.b[2]) / (s.a[0] + s.a[1] + s.a[2]);
        }
        for (std::size_t i = 0; i < sos.count; ++i) {
            const auto& s = sos.sections[i];
            const double bsum = s.b[0] + s.b[1] + s.b[2];
            const double asum = s.a[0] + s.a[1] + s.a[2];
            // A section without DC response (not a low-pass) keeps its gain as designed.
            const bool has_dc = bsum > 1e-300 || bsum < -1e-300;
            const double g = (has_dc ? asum / bsum : 1.0) * (i == 0 ? (has_dc ? total : 1.0) : 1.0);
            for (int k = 0; k < 3; ++k) {
                out.sections[i].b[k] = A::coeff_from(s.b[k] * g);
                out.sections[i].a[k] = A::coeff_from(s.a[k]);
            }
        }
    } else {
        for (std::size_t i = 0; i < sos.count; ++i)
            for (int k = 0; k < 3; ++k) {
                out.sections[i].b[k] = A::coeff_from(sos.sections[i].b[k]);
                out.sections[i].a[k] = A::coeff_from(sos.sections[i].a[k]);
            }
    }
    return out;
}

}  // namespace kinelog::dsp
