#include "kinelog/host/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "kinelog/host/input_error.hpp"

namespace kinelog::host {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool is_angle(KinematicsQuantity q) {
    return q == KinematicsQuantity::shank_angle || q == KinematicsQuantity::thigh_angle ||
           q == KinematicsQuantity::knee_angle;
}

std::size_t known_count(const std::vector<double>& x) {
    return static_cast<std::size_t>(
        std::count_if(x.begin(), x.end(), [](double v) { return is_known(v); }));
}

// A uniformly sampled column seen as a function of time.
struct Series {
    std::span<const double> x;
    double t0 = 0.0;
    double rate = 0.0;
    double at(double t) const { return interpolate_uniform(x, t0, rate, t); }
};

Series series_of(const Kinematics& k, KinematicsQuantity q) {
    return Series{k.column(q), k.time_s.front(), k.sample_rate_hz()};
}

// Pearson correlation of ref(t_i) and est(t_i + lag) over the reference's own samples.
double correlation_at(const Kinematics& ref, const Series& r, const Series& e, double lag,
                      std::size_t min_pairs) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        const double a = r.x[i];
        if (!is_known(a)) continue;
        const double b = e.at(ref.time_s[i] + lag);
        if (!is_known(b)) continue;
        sa += a;
        sb += b;
        saa += a * a;
        sbb += b * b;
        sab += a * b;
        ++n;
    }
    if (n < min_pairs || n < 3) return kNaN;
    const double dn = static_cast<double>(n);
    const double cov = sab - sa * sb / dn;
    const double va = saa - sa * sa / dn;
    const double vb = sbb - sb * sb / dn;
    if (!(va > 0) || !(vb > 0)) return kNaN;
    return cov / std::sqrt(va * vb);
}

}  // namespace

double rms_difference(std::span<const double> ref, std::span<const double> est) {
    if (ref.empty() || ref.size() != est.size()) return kNaN;
    double s = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) s += (ref[i] - est[i]) * (ref[i] - est[i]);
#ifndef KINELOG_MUTANT_RMS_N_MINUS_1
    return std::sqrt(s / static_cast<double>(ref.size()));
#else  // mutation check only (docs/testing.md): divided by n - 1
    return std::sqrt(s / static_cast<double>(ref.size() - 1));
#endif
}

double peak_to_peak(std::span<const double> x) {
    if (x.empty()) return 0.0;
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    return *hi - *lo;
}

std::vector<std::size_t> stride_starts(std::span<const double> x) {
    double sum = 0.0, lo = INFINITY, hi = -INFINITY;
    std::size_t n = 0;
    for (double v : x) {
        if (!is_known(v)) continue;
        sum += v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        ++n;
    }
    std::vector<std::size_t> starts;
    if (n < 3 || !(hi > lo)) return starts;
    const double mean = sum / static_cast<double>(n);
    const double armed_below = mean - 0.2 * (hi - lo);
    bool armed = false;
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (!is_known(x[i])) continue;
        if (x[i] < armed_below) {
            armed = true;
        } else if (armed && x[i] >= mean) {
            starts.push_back(i);
            armed = false;
        }
    }
    return starts;
}

double mean_stride_peak_to_peak(std::span<const double> x, std::span<const std::size_t> starts) {
    double sum = 0.0;
    std::size_t strides = 0;
    for (std::size_t s = 0; s + 1 < starts.size(); ++s) {
        const std::size_t from = starts[s], to = std::min(starts[s + 1], x.size());
        if (to <= from) continue;
        double lo = INFINITY, hi = -INFINITY;
        std::size_t known = 0;
        for (std::size_t i = from; i < to; ++i) {
            if (!is_known(x[i])) continue;
            lo = std::min(lo, x[i]);
            hi = std::max(hi, x[i]);
            ++known;
        }
        if (2 * known < to - from) continue;
        sum += hi - lo;
        ++strides;
    }
    return strides > 0 ? sum / static_cast<double>(strides) : kNaN;
}

std::optional<double> cmc_kadaba(std::span<const double> ref, std::span<const double> est) {
    const std::size_t t_count = ref.size();
    if (t_count < 2 || est.size() != t_count) return std::nullopt;
    constexpr double n_curves = 2.0;
    double grand = 0;
    for (std::size_t t = 0; t < t_count; ++t) grand += ref[t] + est[t];
    grand /= n_curves * static_cast<double>(t_count);
    double within = 0, total = 0;
    for (std::size_t t = 0; t < t_count; ++t) {
        const double mean_t = (ref[t] + est[t]) / n_curves;
        within += (ref[t] - mean_t) * (ref[t] - mean_t) + (est[t] - mean_t) * (est[t] - mean_t);
        total += (ref[t] - grand) * (ref[t] - grand) + (est[t] - grand) * (est[t] - grand);
    }
    const double tt = static_cast<double>(t_count);
#ifndef KINELOG_MUTANT_CMC_WITHIN
    const double numerator = within / (tt * (n_curves - 1.0));
#else  // mutation check only (docs/testing.md): the within-frame variance over T x M
    const double numerator = within / (tt * n_curves);
#endif
    const double denominator = total / (n_curves * tt - 1.0);
    if (!(denominator > 0)) return std::nullopt;
    const double ratio = numerator / denominator;
    if (ratio > 1.0) return std::nullopt;
    return std::sqrt(1.0 - ratio);
}

double interpolate_uniform(std::span<const double> x, double t0, double rate_hz, double t) {
    if (x.empty() || !(rate_hz > 0)) return kNaN;
    const double pos = (t - t0) * rate_hz;
    // Times written with few digits land a hair outside the grid: tolerate 1e-6 sample.
    constexpr double kSlack = 1e-6;
    const double last = static_cast<double>(x.size() - 1);
    if (pos < -kSlack || pos > last + kSlack) return kNaN;
    const double p = std::clamp(pos, 0.0, last);
    const auto i = static_cast<std::size_t>(std::floor(p));
    if (i + 1 >= x.size()) return x[x.size() - 1];
    const double frac = p - static_cast<double>(i);
    if (frac < kSlack) return x[i];
    if (frac > 1.0 - kSlack) return x[i + 1];
    return x[i] + frac * (x[i + 1] - x[i]);
}

Comparison compare_kinematics(const Kinematics& ref, const Kinematics& est,
                              const CompareOptions& options, const std::string& ref_name,
                              const std::string& est_name) {
    if (ref.size() < 2) throw InputError(ref_name, 0, 0, "fewer than two samples to compare");
    if (est.size() < 2) throw InputError(est_name, 0, 0, "fewer than two samples to compare");
    constexpr std::size_t kMinKnown = 3;

    std::vector<KinematicsQuantity> quantities = options.quantities;
    if (quantities.empty()) {
        for (std::size_t i = 0; i < kKinematicsQuantities; ++i) {
            const auto q = static_cast<KinematicsQuantity>(i);
            if (known_count(ref.column(q)) >= kMinKnown && known_count(est.column(q)) >= kMinKnown)
                quantities.push_back(q);
        }
        if (quantities.empty())
            throw InputError(ref_name, 0, 0,
                             "no quantity is known in both " + ref_name + " and " + est_name);
    }
    Comparison c;
    if (options.align_on) {
        c.aligned_on = *options.align_on;
    } else {
        c.aligned_on = std::find(quantities.begin(), quantities.end(),
                                 KinematicsQuantity::shank_angle) != quantities.end()
                           ? KinematicsQuantity::shank_angle
                           : quantities.front();
    }

    const Series r_align = series_of(ref, c.aligned_on);
    const Series e_align = series_of(est, c.aligned_on);
    if (options.max_lag_s > 0) {
        const double dt = 1.0 / ref.sample_rate_hz();
        const auto k_max = static_cast<long>(std::floor(options.max_lag_s / dt));
        // Spurious peaks at lags where the two barely overlap are ruled out by asking for
        // half of the shorter table's known samples.
        const std::size_t min_pairs =
            std::min(known_count(ref.column(c.aligned_on)), known_count(est.column(c.aligned_on))) /
            2;
        std::vector<double> corr(static_cast<std::size_t>(2 * k_max + 1), kNaN);
        long best = 0;
        double best_c = -2.0;
        // Outwards from lag 0, so that of (nearly) equal peaks the smallest lag wins.
        for (long step = 0; step <= 2 * k_max; ++step) {
            const long k = step % 2 ? (step + 1) / 2 : -(step / 2);
            const double v =
                correlation_at(ref, r_align, e_align, static_cast<double>(k) * dt, min_pairs);
            corr[static_cast<std::size_t>(k + k_max)] = v;
            if (is_known(v) && v > best_c + 1e-9) {
                best_c = v;
                best = k;
            }
        }
        if (best_c < -1.5)
            throw InputError(est_name, 0, 0,
                             "cannot align on " + std::string(name_of(c.aligned_on)) +
                                 ": the two tables do not overlap enough in time");
        double delta = 0.0;
        if (best > -k_max && best < k_max) {
            const double cm = corr[static_cast<std::size_t>(best - 1 + k_max)];
            const double cp = corr[static_cast<std::size_t>(best + 1 + k_max)];
            const double denom = cm - 2.0 * best_c + cp;
            if (is_known(cm) && is_known(cp) && denom < 0) delta = 0.5 * (cm - cp) / denom;
        }
        c.lag_s = (static_cast<double>(best) + delta) * dt;
        c.correlation = correlation_at(ref, r_align, e_align, c.lag_s, 0);
    } else {
        c.correlation = correlation_at(ref, r_align, e_align, 0.0, 0);
    }

    c.rate_hz = options.rate_hz > 0 ? options.rate_hz
                                    : std::min(ref.sample_rate_hz(), est.sample_rate_hz());
    const double start =
        std::max(ref.time_s.front(), est.time_s.front() - c.lag_s) + options.trim_s;
    const double end = std::min(ref.time_s.back(), est.time_s.back() - c.lag_s) - options.trim_s;
    if (!(end > start))
        throw InputError(est_name, 0, 0,
                         "no common time span with " + ref_name + " after aligning");
    const auto count =
        static_cast<std::size_t>(std::floor((end - start) * c.rate_hz * (1 + 1e-9))) + 1;
    c.start_s = start;
    c.end_s = start + static_cast<double>(count - 1) / c.rate_hz;

    // Both sides on the common times; NaN where a side is unknown.
    auto on_grid = [&](const Kinematics& k, KinematicsQuantity q, double lag) {
        const Series s = series_of(k, q);
        std::vector<double> x(count);
        for (std::size_t i = 0; i < count; ++i)
            x[i] = s.at(start + static_cast<double>(i) / c.rate_hz + lag);
        return x;
    };

    // Strides from REF, the paper's basis for the percent (mean peak-to-peak per stride).
    if (options.use_strides) {
        if (options.strides_on) {
            c.strides_on = options.strides_on;
        } else if (std::find(quantities.begin(), quantities.end(),
                             KinematicsQuantity::shank_angle) != quantities.end()) {
            c.strides_on = KinematicsQuantity::shank_angle;
        }
    }
    std::vector<std::size_t> starts;
    if (c.strides_on) {
        if (known_count(ref.column(*c.strides_on)) < kMinKnown)
            throw InputError(ref_name, 0, 0,
                             "cannot find strides on " + std::string(name_of(*c.strides_on)) +
                                 ": it is not known");
        starts = stride_starts(on_grid(ref, *c.strides_on, 0.0));
        for (std::size_t i : starts)
            c.stride_starts_s.push_back(start + static_cast<double>(i) / c.rate_hz);
    }

    std::vector<double> a, b;
    for (KinematicsQuantity q : quantities) {
        const std::vector<double> ra = on_grid(ref, q, 0.0);
        const std::vector<double> eb = on_grid(est, q, c.lag_s);
        a.clear();
        b.clear();
        std::vector<double> ref_where_both(count, kNaN);
        for (std::size_t k = 0; k < count; ++k) {
            if (is_known(ra[k]) && is_known(eb[k])) {
                a.push_back(ra[k]);
                b.push_back(eb[k]);
                ref_where_both[k] = ra[k];
            }
        }
        QuantityComparison row;
        row.quantity = q;
        row.samples = a.size();
        row.rms = rms_difference(a, b);
        row.ref_peak_to_peak = peak_to_peak(a);
        row.ref_stride_peak_to_peak =
            c.strides() > 0 ? mean_stride_peak_to_peak(ref_where_both, starts) : kNaN;
        const double basis = is_known(row.ref_stride_peak_to_peak) ? row.ref_stride_peak_to_peak
                                                                   : row.ref_peak_to_peak;
        row.percent = basis > 0 ? 100.0 * row.rms / basis : kNaN;
        row.cmc = cmc_kadaba(a, b);
        c.rows.push_back(row);
    }
    return c;
}

const char* unit_of(KinematicsQuantity q) {
    switch (q) {
        case KinematicsQuantity::shank_angle:
        case KinematicsQuantity::thigh_angle:
        case KinematicsQuantity::knee_angle:
            return "rad";
        case KinematicsQuantity::shank_omega:
        case KinematicsQuantity::thigh_omega:
            return "rad/s";
        case KinematicsQuantity::shank_alpha:
        case KinematicsQuantity::thigh_alpha:
            return "rad/s^2";
        default:
            return "m/s^2";
    }
}

std::optional<KinematicsQuantity> quantity_from_name(const std::string& name) {
    for (std::size_t i = 0; i < kKinematicsQuantities; ++i) {
        const auto q = static_cast<KinematicsQuantity>(i);
        if (name_of(q) == name) return q;
    }
    return std::nullopt;
}

ComparisonCells comparison_cells(const QuantityComparison& r) {
    auto fmt = [](const char* f, double v) {
        char b[48];
        std::snprintf(b, sizeof b, f, v);
        return std::string(b);
    };
    return {fmt("%.6g", r.rms), fmt("%.3g", r.percent),
            r.cmc ? fmt("%.4f", *r.cmc) : std::string("undefined"),
            fmt("%.6g", is_known(r.ref_stride_peak_to_peak) ? r.ref_stride_peak_to_peak
                                                            : r.ref_peak_to_peak)};
}

std::string format_comparison(const Comparison& c, const std::string& ref_name,
                              const std::string& est_name) {
    std::string out;
    char line[256];
    out += "reference: " + ref_name + "\nestimate:  " + est_name + "\n";
    std::snprintf(line, sizeof line,
                  "alignment: on %s, estimate lag %+.4f s (est(t + lag) matches ref(t)), "
                  "correlation %.4f\n",
                  std::string(name_of(c.aligned_on)).c_str(), c.lag_s, c.correlation);
    out += line;
    std::snprintf(line, sizeof line, "common times: %.6g-%.6g s at %.6g Hz\n", c.start_s, c.end_s,
                  c.rate_hz);
    out += line;
    if (c.strides() > 0) {
        std::snprintf(line, sizeof line,
                      "strides: %zu on %s (%.6g-%.6g s); %% p2p is of the reference's mean "
                      "peak-to-peak per stride\n\n",
                      c.strides(), std::string(name_of(*c.strides_on)).c_str(),
                      c.stride_starts_s.front(), c.stride_starts_s.back());
    } else {
        out += c.strides_on
                   ? "strides: no complete stride found on " + std::string(name_of(*c.strides_on)) +
                         "; % p2p is of the reference's peak-to-peak over the trial\n\n"
                   : std::string(
                         "strides: not used; % p2p is of the reference's peak-to-peak over the "
                         "trial\n\n");
    }
    std::snprintf(line, sizeof line, "%-12s %-8s %7s %12s %8s %8s %12s\n", "quantity", "unit",
                  "samples", "RMS", "% p2p", "CMC", "ref p2p");
    out += line;
    for (const QuantityComparison& r : c.rows) {
        const ComparisonCells cells = comparison_cells(r);
        std::snprintf(line, sizeof line, "%-12s %-8s %7zu %12s %8s %8s %12s",
                      std::string(name_of(r.quantity)).c_str(), unit_of(r.quantity), r.samples,
                      cells.rms.c_str(), cells.percent.c_str(), cells.cmc.c_str(),
                      cells.ref_peak_to_peak.c_str());
        out += line;
        if (is_angle(r.quantity) && is_known(r.rms)) {
            std::snprintf(line, sizeof line, "   (RMS %.3g deg)", r.rms * 180.0 / M_PI);
            out += line;
        }
        out += "\n";
    }
    return out;
}

std::string comparison_json(const Comparison& c, const std::string& ref_name,
                            const std::string& est_name) {
    auto num = [](double v) { return is_known(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    nlohmann::json j;
    j["reference"] = ref_name;
    j["estimate"] = est_name;
    j["aligned_on"] = std::string(name_of(c.aligned_on));
    j["lag_s"] = c.lag_s;
    j["correlation"] = num(c.correlation);
    j["rate_hz"] = c.rate_hz;
    j["start_s"] = c.start_s;
    j["end_s"] = c.end_s;
    j["strides_on"] = c.strides_on ? nlohmann::json(std::string(name_of(*c.strides_on)))
                                   : nlohmann::json(nullptr);
    j["strides"] = c.strides();
    j["stride_starts_s"] = c.stride_starts_s;
    j["quantities"] = nlohmann::json::array();
    for (const QuantityComparison& r : c.rows) {
        nlohmann::json q;
        q["quantity"] = std::string(name_of(r.quantity));
        q["unit"] = unit_of(r.quantity);
        q["samples"] = r.samples;
        q["rms"] = num(r.rms);
        q["percent_of_peak_to_peak"] = num(r.percent);
        q["ref_peak_to_peak"] = num(r.ref_peak_to_peak);
        q["ref_mean_stride_peak_to_peak"] = num(r.ref_stride_peak_to_peak);
        q["percent_basis"] =
            is_known(r.ref_stride_peak_to_peak) ? "mean stride peak-to-peak" : "trial peak-to-peak";
        q["cmc"] = r.cmc ? nlohmann::json(*r.cmc) : nlohmann::json(nullptr);
        j["quantities"].push_back(q);
    }
    return j.dump(2) + "\n";
}

}  // namespace kinelog::host
