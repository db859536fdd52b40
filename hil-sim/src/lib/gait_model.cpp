#include "kinelog/sim/gait_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include "kinelog/host/input_error.hpp"

namespace kinelog::sim {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
    std::vector<std::string> fields;
    std::string field;
    std::istringstream in(line);
    while (std::getline(in, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    return fields;
}

std::string trim(std::string s) {
    const auto first = s.find_first_not_of(" \t\r");
    if (first == std::string::npos) return {};
    const auto last = s.find_last_not_of(" \t\r");
    return s.substr(first, last - first + 1);
}

bool parse_double(const std::string& text, double& out) {
    const std::string t = trim(text);
    if (t.empty()) return false;
    std::size_t used = 0;
    try {
        out = std::stod(t, &used);
    } catch (const std::exception&) {
        return false;
    }
    return used == t.size() && std::isfinite(out);
}

// 1-based column of field `index` in `line` (for messages).
std::size_t column_of(const std::string& line, std::size_t index) {
    std::size_t col = 1;
    for (std::size_t i = 0, f = 0; i < line.size() && f < index; ++i) {
        ++col;
        if (line[i] == ',') ++f;
    }
    return col;
}

}  // namespace

WinterCurves load_winter_csv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw host::InputError(path, 0, 0, "cannot open the Winter gait curves");
    WinterCurves curves;
    std::string line;
    std::size_t line_no = 0;
    int hip_col = -1;
    int knee_col = -1;
    int grf_col = -1;
    bool units_seen = false;
    bool done = false;
    std::vector<double> percent;
    while (!done && std::getline(in, line)) {
        ++line_no;
        if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // BOM
        const auto fields = split_csv(line);
        const std::string first = fields.empty() ? std::string() : trim(fields[0]);
        auto value_after_label = [&](double& out) {
            for (std::size_t i = 1; i < fields.size(); ++i) {
                if (trim(fields[i]).empty()) continue;
                if (!parse_double(fields[i], out))
                    throw host::InputError(path, line_no, column_of(line, i),
                                           "expected a number after '" + first + "'");
                return;
            }
            throw host::InputError(path, line_no, 0, "no value after '" + first + "'");
        };
        if (hip_col < 0) {
            if (first.rfind("Gait cycle duration", 0) == 0) {
                value_after_label(curves.cycle_s);
            } else if (first.rfind("Walking speed", 0) == 0) {
                value_after_label(curves.speed_m_s);
            } else {
                for (std::size_t i = 0; i < fields.size(); ++i) {
                    const std::string f = trim(fields[i]);
                    if (f == "hip angle") hip_col = static_cast<int>(i);
                    if (f == "knee angle") knee_col = static_cast<int>(i);
                    if (f == "vertical GRF") grf_col = static_cast<int>(i);
                }
                if ((hip_col < 0) != (knee_col < 0))
                    throw host::InputError(path, line_no, 0,
                                           "header needs both 'hip angle' and 'knee angle'");
            }
            continue;
        }
        if (!units_seen) {  // the "(deg)" line under the header
            units_seen = true;
            if (trim(fields.size() > static_cast<std::size_t>(hip_col)
                         ? fields[static_cast<std::size_t>(hip_col)]
                         : std::string()) != "(deg)")
                throw host::InputError(path, line_no, 0, "expected the units line with (deg)");
            continue;
        }
        if (first.empty()) {  // the blank row that ends the table
            done = true;
            break;
        }
        const auto need = static_cast<std::size_t>(std::max(hip_col, knee_col));
        if (fields.size() <= need)
            throw host::InputError(path, line_no, 0, "row has too few fields");
        double pct = 0.0;
        double hip = 0.0;
        double knee = 0.0;
        if (fields.size() < 2 || !parse_double(fields[1], pct))
            throw host::InputError(path, line_no, column_of(line, 1), "bad % gait cycle");
        if (!parse_double(fields[static_cast<std::size_t>(hip_col)], hip))
            throw host::InputError(
                path, line_no, column_of(line, static_cast<std::size_t>(hip_col)), "bad hip angle");
        if (!parse_double(fields[static_cast<std::size_t>(knee_col)], knee))
            throw host::InputError(path, line_no,
                                   column_of(line, static_cast<std::size_t>(knee_col)),
                                   "bad knee angle");
        if (grf_col >= 0) {
            double grf = 0.0;
            const auto c = static_cast<std::size_t>(grf_col);
            if (fields.size() <= c || !parse_double(fields[c], grf))
                throw host::InputError(path, line_no, column_of(line, c), "bad vertical GRF");
            curves.vertical_grf.push_back(grf);
        }
        percent.push_back(pct);
        curves.hip_deg.push_back(hip);
        curves.knee_deg.push_back(knee);
    }
    if (hip_col < 0) throw host::InputError(path, line_no, 0, "no 'hip angle' header found");
    if (!(curves.cycle_s > 0.0) || !(curves.speed_m_s > 0.0))
        throw host::InputError(path, 0, 0, "missing 'Gait cycle duration' or 'Walking speed'");
    if (percent.size() < 11)
        throw host::InputError(path, line_no, 0, "too few samples of the gait cycle");
    // Uniform steps from 0 to 100 %; the 100 % sample repeats the next cycle's start.
    const double step = percent[1] - percent[0];
    for (std::size_t i = 0; i < percent.size(); ++i) {
        if (std::abs(percent[i] - static_cast<double>(i) * step - percent[0]) > 1e-6)
            throw host::InputError(path, 0, 0, "% gait cycle is not uniformly spaced");
    }
    if (std::abs(percent.front()) > 1e-9 || std::abs(percent.back() - 100.0) > 1e-9)
        throw host::InputError(path, 0, 0, "% gait cycle must run from 0 to 100");
    curves.hip_deg.pop_back();
    curves.knee_deg.pop_back();
    if (!curves.vertical_grf.empty()) curves.vertical_grf.pop_back();
    return curves;
}

double foot_off_phase(const WinterCurves& curves) {
    const std::vector<double>& f = curves.vertical_grf;
    if (f.size() < 3) return kDefaultFootOffPhase;
    // After the stance's largest force, the first fall through the threshold.
    const auto peak = static_cast<std::size_t>(std::max_element(f.begin(), f.end()) - f.begin());
    for (std::size_t i = peak; i + 1 < f.size(); ++i) {
        if (f[i] >= kFootOffForceN_kg && f[i + 1] < kFootOffForceN_kg) {
            const double u = (f[i] - kFootOffForceN_kg) / (f[i] - f[i + 1]);
            return (static_cast<double>(i) + u) / static_cast<double>(f.size());
        }
    }
    return kDefaultFootOffPhase;
}

FourierSeries FourierSeries::fit(std::span<const double> samples, int harmonics) {
    const auto n = static_cast<Eigen::Index>(samples.size());
    const Eigen::Index unknowns = 1 + 2 * harmonics;
    Eigen::MatrixXd design(n, unknowns);
    Eigen::VectorXd y(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const double p = static_cast<double>(i) / static_cast<double>(n);
        design(i, 0) = 1.0;
        for (int k = 1; k <= harmonics; ++k) {
            const double w = 2.0 * kPi * k * p;
            design(i, 2 * k - 1) = std::cos(w);
            design(i, 2 * k) = std::sin(w);
        }
        y(i) = samples[static_cast<std::size_t>(i)];
    }
    const Eigen::VectorXd c = design.colPivHouseholderQr().solve(y);
    FourierSeries s;
    s.a0_ = c(0);
    for (int k = 1; k <= harmonics; ++k) {
        s.a_.push_back(c(2 * k - 1));
        s.b_.push_back(c(2 * k));
    }
    return s;
}

Jet FourierSeries::at_phase(double p) const {
    Jet j{a0_, 0.0, 0.0};
    for (std::size_t i = 0; i < a_.size(); ++i) {
        const double w = 2.0 * kPi * static_cast<double>(i + 1);
        const double c = std::cos(w * p);
        const double s = std::sin(w * p);
        j.value += a_[i] * c + b_[i] * s;
        j.d1 += w * (-a_[i] * s + b_[i] * c);
        j.d2 -= w * w * (a_[i] * c + b_[i] * s);
    }
    return j;
}

// The transitions between standing and walking have continuous acceleration.
Jet smoothstep(double t, double t0, double duration) {
    if (duration <= 0.0) return {t >= t0 ? 1.0 : 0.0, 0.0, 0.0};
    const double u = (t - t0) / duration;
    if (u <= 0.0) return {};
    if (u >= 1.0) return {1.0, 0.0, 0.0};
    const double u2 = u * u;
    const double u3 = u2 * u;
    const double value = u3 * (10.0 - 15.0 * u + 6.0 * u2);
    const double d1 = 30.0 * u2 * (1.0 - u) * (1.0 - u) / duration;
    const double d2 = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration);
    return {value, d1, d2};
}

Jet product(const Jet& a, const Jet& b) {
    return {a.value * b.value, a.d1 * b.value + a.value * b.d1,
            a.d2 * b.value + 2.0 * a.d1 * b.d1 + a.value * b.d2};
}

Vec2 proximal_acc(const SegmentMotion& m, double length) {
    const double s = std::sin(m.phi);
    const double c = std::cos(m.phi);
    const double om2 = m.omega * m.omega;
    return {length * (-c * m.alpha + s * om2), length * (-s * m.alpha - c * om2)};
}

// Sum of sines: value and derivatives of a postural sway component.
static Jet sway(double t, double amp_rad, double hz, double phase) {
    const double w = 2.0 * kPi * hz;
    return {amp_rad * std::sin(w * t + phase), amp_rad * w * std::cos(w * t + phase),
            -amp_rad * w * w * std::sin(w * t + phase)};
}

BodyState quiet_standing_state(double t, const BodyGeometry& body, const Jet& envelope) {
    constexpr double kDeg = kPi / 180.0;
    const Jet sh0 = sway(t, 0.6 * kDeg, 0.25, 0.0);
    const Jet sh1 = sway(t, 0.3 * kDeg, 0.7, 1.0);
    const Jet th1 = sway(t, 0.2 * kDeg, 0.4, 2.0);
    const Jet shank = product(envelope, {sh0.value + sh1.value, sh0.d1 + sh1.d1, sh0.d2 + sh1.d2});
    const Jet thigh =
        product(envelope, {0.8 * (sh0.value + sh1.value) + th1.value,
                           0.8 * (sh0.d1 + sh1.d1) + th1.d1, 0.8 * (sh0.d2 + sh1.d2) + th1.d2});
    return foot_on_ground(shank, thigh, body);
}

BodyState foot_on_ground(const Jet& shank, const Jet& thigh, const BodyGeometry& body) {
    BodyState s;
    s.shank = {shank.value, shank.d1, shank.d2};
    s.thigh = {thigh.value, thigh.d1, thigh.d2};
    s.knee_acc = proximal_acc(s.shank, body.shank_length_m);
    const Vec2 rel = proximal_acc(s.thigh, body.thigh_length_m);
    s.hip_acc = {s.knee_acc.x + rel.x, s.knee_acc.y + rel.y};
    return s;
}

double stride_time_s(double speed_kmh, const SpeedScaling& scaling) {
    return scaling.reference_stride_s *
           std::pow(speed_kmh / scaling.reference_speed_kmh, -scaling.cadence_exponent);
}

AxisForce specific_force(const SegmentMotion& m, Vec2 a0, double r_m, double g) {
    const double s = std::sin(m.phi);
    const double c = std::cos(m.phi);
    // u_t = (cos phi, sin phi), u_r = (-sin phi, cos phi).
    const double a0_t = a0.x * c + a0.y * s;
    const double a0_r = -a0.x * s + a0.y * c;
    return {a0_t + g * s + r_m * m.alpha, a0_r + g * c + r_m * m.omega * m.omega};
}

AxisForce knee_acc_shank_frame(const BodyState& st) {
    const double s = std::sin(st.shank.phi);
    const double c = std::cos(st.shank.phi);
    return {st.knee_acc.x * c + st.knee_acc.y * s, -st.knee_acc.x * s + st.knee_acc.y * c};
}

WalkingModel::WalkingModel(const WinterCurves& curves, const WalkTiming& timing,
                           const BodyGeometry& body, const SpeedScaling& scaling, int harmonics)
    : hip_(FourierSeries::fit(curves.hip_deg, harmonics)),
      knee_(FourierSeries::fit(curves.knee_deg, harmonics)),
      timing_(timing),
      body_(body),
      foot_off_phase_(sim::foot_off_phase(curves)) {
    const double ratio = timing.speed_kmh / scaling.reference_speed_kmh;
    stride_s_ = stride_time_s(timing.speed_kmh, scaling);
    amplitude_ = scaling.reference_amplitude * std::pow(ratio, scaling.amplitude_exponent);
}

std::vector<host::GaitEventTime> WalkingModel::events(double duration_s) const {
    // Winter's phase 0 is heel strike, so the events repeat every stride from the moment
    // walking starts; the first heel strike, at the end of standing, has no motion yet and
    // belongs to the standing.
    std::vector<host::GaitEventTime> out;
    const double end_s = std::min(duration_s, timing_.stand_s + timing_.walk_s + 1e-9);
    for (int k = 0;; ++k) {
        const double ic = timing_.stand_s + static_cast<double>(k) * stride_s_;
        const double fc = ic + foot_off_phase_ * stride_s_;
        if (ic > end_s) break;
        if (k > 0) out.push_back({ic, gait::EventKind::initial_contact});
        if (fc <= end_s) out.push_back({fc, gait::EventKind::final_contact});
    }
    return out;
}

BodyState WalkingModel::at(double t) const {
    constexpr double kDeg = kPi / 180.0;
    BodyState st;
    const double f = 1.0 / stride_s_;
    const double tw = t - timing_.stand_s;
    double p = tw * f;
    p -= std::floor(p);
    st.gait_phase = p;
    st.walking = tw >= 0.0;
    Jet w = smoothstep(t, timing_.stand_s, timing_.ramp_s);
    if (std::isfinite(timing_.walk_s)) {
        const Jet down =
            smoothstep(t, timing_.stand_s + timing_.walk_s - timing_.ramp_s, timing_.ramp_s);
        w = product(w, Jet{1.0 - down.value, -down.d1, -down.d2});
        st.walking = st.walking && tw <= timing_.walk_s;
    }

    // Angles scaled about their cycle mean, converted to rad and to time derivatives.
    auto scaled = [&](const FourierSeries& s) {
        const Jet j = s.at_phase(p);
        return Jet{(s.mean() + amplitude_ * (j.value - s.mean())) * kDeg,
                   amplitude_ * j.d1 * f * kDeg, amplitude_ * j.d2 * f * f * kDeg};
    };
    const Jet hip = product(w, scaled(hip_));
    const Jet knee = product(w, scaled(knee_));
    st.thigh = {hip.value, hip.d1, hip.d2};
    st.shank = {hip.value - knee.value, hip.d1 - knee.d1, hip.d2 - knee.d2};

    // Hip path on the treadmill, relative to a frame moving with the mean speed: each
    // step vaults over the stance leg (inverted pendulum), so the hip is lowest and
    // fastest at double support (phase 0 and 0.5) and highest and slowest at mid-stance;
    // both excursions run at twice the stride frequency.
    const double w2 = 4.0 * kPi * f;
    const double ph = 4.0 * kPi * p;
    const double yv = body_.hip_vertical_m;
    const double xv = body_.hip_forward_m;
    const Jet y{-yv * std::cos(ph), yv * w2 * std::sin(ph), yv * w2 * w2 * std::cos(ph)};
    const Jet x{xv * std::sin(ph), xv * w2 * std::cos(ph), -xv * w2 * w2 * std::sin(ph)};
    const Jet hx = product(w, x);
    const Jet hy = product(w, y);
    st.hip_pos = {hx.value, hy.value};
    st.hip_acc = {hx.d2, hy.d2};

    // Knee = hip + L (sin phi, -cos phi); differentiate twice.
    const double s = std::sin(st.thigh.phi);
    const double c = std::cos(st.thigh.phi);
    const double om2 = st.thigh.omega * st.thigh.omega;
    const double l = body_.thigh_length_m;
    st.knee_pos = {st.hip_pos.x + l * s, st.hip_pos.y - l * c};
    st.knee_acc = {st.hip_acc.x + l * (st.thigh.alpha * c - om2 * s),
                   st.hip_acc.y + l * (st.thigh.alpha * s + om2 * c)};
    return st;
}

}  // namespace kinelog::sim
