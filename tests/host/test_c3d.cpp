// C3D reader and writer: the real Qualisys file, every processor format and data kind
// made from it by the writer, the writer's bytes and the reader's values against bytes
// taken from the C3D User Guide by hand (so that a fault shared by writer and reader, which
// a round trip cannot see, shows), and malformed images with the message they must give.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "kinelog/host/c3d.hpp"
#include "kinelog/host/input_error.hpp"

namespace c3d = kinelog::host::c3d;

namespace {

const std::string kQualisys = std::string(KINELOG_SHARED_DATA) + "/c3d/qualisys-gait.c3d";

const c3d::File& qualisys() {
    static const c3d::File f = c3d::read(kQualisys);
    return f;
}

std::vector<std::uint8_t> qualisys_image() {
    static const std::vector<std::uint8_t> image =
        c3d::serialise(qualisys(), c3d::Processor::intel, true);
    return image;
}

// Expects parse() to throw an InputError whose message contains every fragment.
void expect_error(const std::vector<std::uint8_t>& image,
                  const std::vector<std::string>& fragments) {
    try {
        (void)c3d::parse(image, "bad.c3d");
        ADD_FAILURE() << "no error for a malformed image";
    } catch (const kinelog::host::InputError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.rfind("bad.c3d: ", 0), 0u) << msg;
        for (const auto& frag : fragments) EXPECT_NE(msg.find(frag), std::string::npos) << msg;
    }
}

std::size_t param_start(const std::vector<std::uint8_t>& image) { return (image[0] - 1u) * 512u; }

// Offset of the record of parameter `name` (upper case) in an Intel image.
std::size_t record_offset(const std::vector<std::uint8_t>& image, const std::string& name) {
    std::size_t pos = param_start(image) + 4;
    while (true) {
        const auto nchars = static_cast<std::size_t>(
            std::abs(static_cast<int>(static_cast<std::int8_t>(image[pos]))));
        if (nchars == 0) return 0;
        const std::string rec(reinterpret_cast<const char*>(&image[pos + 2]), nchars);
        if (rec == name && static_cast<std::int8_t>(image[pos + 1]) > 0) return pos;
        const std::size_t off_pos = pos + 2 + nchars;
        const auto next = static_cast<std::size_t>(image[off_pos] | (image[off_pos + 1] << 8));
        pos = off_pos + next;
    }
}

}  // namespace

TEST(C3d, ReadsTheRealQualisysFile) {
    const c3d::File& f = qualisys();
    EXPECT_EQ(f.processor, c3d::Processor::intel);
    EXPECT_TRUE(f.float_data);
    EXPECT_EQ(f.point_count, 55u);
    ASSERT_EQ(f.labels.size(), 55u);
    EXPECT_DOUBLE_EQ(f.point_rate, 200.0);
    EXPECT_EQ(f.frame_count, 340u);
    EXPECT_EQ(f.first_frame, 705u);
    EXPECT_EQ(f.units, "mm");
    EXPECT_DOUBLE_EQ(f.metres_per_unit("x"), 0.001);
    EXPECT_EQ(f.analog_per_frame, 690u);
    for (const char* name : {"L_FTC", "R_FTC", "L_FLE", "R_FLE", "L_FAL", "R_FAL"})
        EXPECT_TRUE(f.label_index(name).has_value()) << name;
    // Coordinates are plausible lab positions in millimetres, and some samples are valid.
    const std::size_t knee = *f.label_index("R_FLE");
    std::size_t valid = 0;
    for (std::size_t fr = 0; fr < f.frame_count; ++fr) {
        const auto& s = f.at(fr, knee);
        if (!s.valid()) continue;
        ++valid;
        EXPECT_LT(std::fabs(s.x), 10000.0f);
        EXPECT_LT(std::fabs(s.y), 10000.0f);
        EXPECT_GT(s.z, 200.0f);  // a knee is 0.3-0.7 m above the floor
        EXPECT_LT(s.z, 800.0f);
    }
    EXPECT_GT(valid, 300u);
    ASSERT_NE(f.find("POINT", "LABELS"), nullptr);
    EXPECT_EQ(f.find("point", "labels")->type, -1);
}

TEST(C3d, IntelFloatRoundTripIsExact) {
    const c3d::File g = c3d::parse(qualisys_image(), "intel.c3d");
    const c3d::File& f = qualisys();
    ASSERT_EQ(g.points.size(), f.points.size());
    for (std::size_t k = 0; k < f.points.size(); ++k) {
        EXPECT_EQ(g.points[k].valid(), f.points[k].valid());
        if (f.points[k].valid()) {
            EXPECT_FLOAT_EQ(g.points[k].x, f.points[k].x);
        }
    }
    EXPECT_EQ(g.analog, f.analog);
    EXPECT_EQ(g.parameters.size(), f.parameters.size());
}

class C3dFormats : public ::testing::TestWithParam<std::tuple<c3d::Processor, bool>> {};

TEST_P(C3dFormats, ConvertedRealFileReadsBackTheSame) {
    const auto [proc, float_data] = GetParam();
    const c3d::File& f = qualisys();
    const auto image = c3d::serialise(f, proc, float_data);
    // The processor byte as the C3D User Guide numbers it (83 + 1 Intel, 2 DEC, 3 MIPS).
    const std::uint8_t processor_byte =
        proc == c3d::Processor::intel ? 84 : (proc == c3d::Processor::dec ? 85 : 86);
    EXPECT_EQ(image[param_start(image) + 3], processor_byte);
    const c3d::File g = c3d::parse(image, "converted.c3d");
    EXPECT_EQ(g.processor, proc);
    EXPECT_EQ(g.float_data, float_data);
    EXPECT_EQ(g.labels, f.labels);
    EXPECT_EQ(g.units, f.units);
    EXPECT_DOUBLE_EQ(g.point_rate, f.point_rate);
    EXPECT_EQ(g.frame_count, f.frame_count);
    EXPECT_EQ(g.first_frame, f.first_frame);
    EXPECT_EQ(g.analog_per_frame, f.analog_per_frame);
    ASSERT_EQ(g.points.size(), f.points.size());
    // Integer data are quantised to POINT:SCALE; floats (IEEE or DEC) are exact.
    const double tol = float_data ? 0.0 : 0.5 * static_cast<double>(g.point_scale) + 1e-3;
    if (!float_data) {
        EXPECT_GT(g.point_scale, 0.0f);
    }
    std::size_t valid = 0;
    for (std::size_t k = 0; k < f.points.size(); ++k) {
        ASSERT_EQ(g.points[k].valid(), f.points[k].valid()) << k;
        if (!f.points[k].valid()) continue;
        ++valid;
        EXPECT_NEAR(g.points[k].x, f.points[k].x, tol);
        EXPECT_NEAR(g.points[k].y, f.points[k].y, tol);
        EXPECT_NEAR(g.points[k].z, f.points[k].z, tol);
    }
    EXPECT_GT(valid, 1000u);
    if (float_data) {
        EXPECT_EQ(g.analog, f.analog);  // the analog section was stepped over right
    }
    // Every float parameter survives the format change.
    ASSERT_EQ(g.parameters.size(), f.parameters.size());
    const auto* rate = g.find("ANALOG", "RATE");
    ASSERT_NE(rate, nullptr);
    EXPECT_EQ(rate->number(), f.find("ANALOG", "RATE")->number());
}

INSTANTIATE_TEST_SUITE_P(
    AllProcessors, C3dFormats,
    ::testing::Combine(::testing::Values(c3d::Processor::intel, c3d::Processor::dec,
                                         c3d::Processor::mips),
                       ::testing::Bool()),
    [](const ::testing::TestParamInfo<std::tuple<c3d::Processor, bool>>& param_info) {
        return std::string(c3d::processor_name(std::get<0>(param_info.param))) +
               (std::get<1>(param_info.param) ? "Float" : "Integer");
    });

TEST(C3d, DecFloatEncodingMatchesTheVaxLayout) {
    // 1.0 in VAX F_floating is the 16-bit words 0x4080, 0x0000 (exponent 129, bias 128).
    c3d::File f = qualisys();
    const auto image = c3d::serialise(f, c3d::Processor::dec, true);
    // Header word 11-12: the frame rate 200.0 = 0.78125 * 2^8 -> VAX 0x4448 0x0000.
    EXPECT_EQ(image[20], 0x48);
    EXPECT_EQ(image[21], 0x44);
    EXPECT_EQ(image[22], 0x00);
    EXPECT_EQ(image[23], 0x00);
}

// ---- bytes from the specification ----
// C3D User Guide: 16-bit words are little-endian for Intel (processor byte 84) and DEC (85),
// big-endian for MIPS (86); floats are IEEE 754 for Intel and MIPS (in the integers' byte
// order) and VAX F_floating for DEC: sign, 8-bit exponent with bias 128, 23 fraction bits of
// a mantissa 0.1f (value = 0.1f x 2^(e - 128)), stored as two little-endian 16-bit words,
// the one with sign and exponent first. Each value below was encoded by hand from that
// (1.0 = 0.5 x 2^1: e = 129, word 0x4080; -2.5 = -0.625 x 2^2: e = 130, word 0xC120;
// 100.0 = 0.78125 x 2^7: e = 135, word 0x43C8; 0.5: e = 128, word 0x4000), and a VAX zero
// is all-zero bytes.
namespace {

struct SpecFloat {
    float value;
    std::array<std::uint8_t, 4> dec, mips;
};
constexpr std::array<SpecFloat, 6> kSpecFloats{{
    {1.0f, {0x80, 0x40, 0x00, 0x00}, {0x3f, 0x80, 0x00, 0x00}},
    {-2.5f, {0x20, 0xc1, 0x00, 0x00}, {0xc0, 0x20, 0x00, 0x00}},
    {100.0f, {0xc8, 0x43, 0x00, 0x00}, {0x42, 0xc8, 0x00, 0x00}},
    {0.5f, {0x00, 0x40, 0x00, 0x00}, {0x3f, 0x00, 0x00, 0x00}},
    {-1.0f, {0x80, 0xc0, 0x00, 0x00}, {0xbf, 0x80, 0x00, 0x00}},
    {0.0f, {0x00, 0x00, 0x00, 0x00}, {0x00, 0x00, 0x00, 0x00}},
}};

std::array<std::uint8_t, 4> spec_float(float v, c3d::Processor proc) {
    for (const SpecFloat& f : kSpecFloats)
        if (std::bit_cast<std::uint32_t>(f.value) == std::bit_cast<std::uint32_t>(v))
            return proc == c3d::Processor::dec ? f.dec : f.mips;
    ADD_FAILURE() << v << " is not in the table of hand-encoded floats";
    return {};
}

// Two frames of two points (x, y, z, residual; a negative residual: invalid), in values
// the table holds.
constexpr float kSpecPoints[2][2][4] = {
    {{1.0f, -2.5f, 100.0f, 0.5f}, {-1.0f, 0.5f, 1.0f, 0.0f}},
    {{0.5f, 1.0f, -2.5f, -1.0f}, {100.0f, -1.0f, 0.5f, 1.0f}},
};

// A C3D file built byte by byte from the User Guide, not by the writer: the header block,
// one parameter block (group POINT and its parameters USED, SCALE, RATE, DATA_START,
// FRAMES, LABELS, UNITS; UNITS locked and last, its offset word 0), float point data.
std::vector<std::uint8_t> hand_built(c3d::Processor proc) {
    std::vector<std::uint8_t> b(3 * 512, 0);
    auto w16 = [&](std::size_t at, std::uint16_t v) {
        const auto hi = static_cast<std::uint8_t>(v >> 8), lo = static_cast<std::uint8_t>(v);
        b[at] = proc == c3d::Processor::mips ? hi : lo;
        b[at + 1] = proc == c3d::Processor::mips ? lo : hi;
    };
    auto f32 = [&](std::size_t at, float v) {
        const auto bytes = spec_float(v, proc);
        std::copy(bytes.begin(), bytes.end(), b.begin() + static_cast<std::ptrdiff_t>(at));
    };
    // Header: word 1 parameter block 2 and key 0x50, word 2 points, 3 analog values per
    // frame, 4 first frame, 5 last frame, 6 interpolation gap, 7-8 scale (negative: float
    // data), 9 data start block, 10 analog samples per frame, 11-12 frame rate.
    b[0] = 2;
    b[1] = 0x50;
    w16(2, 2);
    w16(4, 0);
    w16(6, 1);
    w16(8, 2);
    w16(10, 0);
    f32(12, -1.0f);
    w16(16, 3);
    w16(18, 0);
    f32(20, 100.0f);
    // Parameter header: two reserved bytes (0x01, 0x50 by convention), the number of
    // parameter blocks, the processor type.
    std::size_t at = 512;
    b[at++] = 0x01;
    b[at++] = 0x50;
    b[at++] = 1;
    b[at++] = proc == c3d::Processor::dec ? 85 : 86;
    // A record: signed name length (negative: locked), group id (negative for a group),
    // the name, a 16-bit offset from that word to the next record (0 for the last), then
    // for a parameter its type (-1 char, 2 int16, 4 float), dimensions and data, and a
    // description (length byte, no text here).
    auto record = [&](std::int8_t nchars, std::int8_t id, const std::string& name,
                      const std::vector<std::uint8_t>& body, bool last) {
        b[at++] = static_cast<std::uint8_t>(nchars);
        b[at++] = static_cast<std::uint8_t>(id);
        for (char c : name) b[at++] = static_cast<std::uint8_t>(c);
        w16(at, last ? 0 : static_cast<std::uint16_t>(body.size() + 3));
        at += 2;
        for (std::uint8_t v : body) b[at++] = v;
        b[at++] = 0;  // description length
    };
    auto int_body = [&](std::uint16_t v) {
        std::vector<std::uint8_t> body{0x02, 0x00, 0, 0};
        const auto hi = static_cast<std::uint8_t>(v >> 8), lo = static_cast<std::uint8_t>(v);
        body[2] = proc == c3d::Processor::mips ? hi : lo;
        body[3] = proc == c3d::Processor::mips ? lo : hi;
        return body;
    };
    auto float_body = [&](float v) {
        std::vector<std::uint8_t> body{0x04, 0x00};
        const auto bytes = spec_float(v, proc);
        body.insert(body.end(), bytes.begin(), bytes.end());
        return body;
    };
    auto chars_body = [](const std::vector<std::uint8_t>& dims, const std::string& text) {
        std::vector<std::uint8_t> body;
        body.push_back(0xff);
        body.push_back(static_cast<std::uint8_t>(dims.size()));
        for (std::uint8_t d : dims) body.push_back(d);
        for (char c : text) body.push_back(static_cast<std::uint8_t>(c));
        return body;
    };
    record(5, -1, "POINT", {}, false);
    record(4, 1, "USED", int_body(2), false);
    record(5, 1, "SCALE", float_body(-1.0f), false);
    record(4, 1, "RATE", float_body(100.0f), false);
    record(10, 1, "DATA_START", int_body(3), false);
    record(6, 1, "FRAMES", int_body(2), false);
    record(6, 1, "LABELS", chars_body({4, 2}, "LHEERHEE"), false);
    record(-5, 1, "UNITS", chars_body({2}, "mm"), true);
    // Point data from block 3: per frame, per point, X Y Z residual.
    at = 1024;
    for (const auto& frame : kSpecPoints)
        for (const auto& point : frame)
            for (float v : point) {
                f32(at, v);
                at += 4;
            }
    return b;
}

// The same content as a File, for the writer.
c3d::File spec_file() {
    c3d::File f;
    f.point_rate = 100.0;
    f.first_frame = 1;
    f.frame_count = 2;
    f.point_count = 2;
    f.labels = {"LHEE", "RHEE"};
    f.units = "mm";
    f.groups.push_back(c3d::Group{"POINT", "", 1, false});
    auto parameter = [&](const char* name, std::int8_t type, std::vector<std::uint8_t> dims) {
        c3d::Parameter p;
        p.group = "POINT";
        p.name = name;
        p.type = type;
        p.dims = std::move(dims);
        f.parameters.push_back(p);
        return &f.parameters.back();
    };
    parameter("RATE", 4, {})->floats = {100.0f};
    parameter("SCALE", 4, {})->floats = {-1.0f};
    const std::string labels = "LHEERHEE", units = "mm";
    parameter("LABELS", -1, {4, 2})->bytes.assign(labels.begin(), labels.end());
    parameter("UNITS", -1, {2})->bytes.assign(units.begin(), units.end());
    for (const auto& frame : kSpecPoints)
        for (const auto& p : frame) f.points.push_back(c3d::PointSample{p[0], p[1], p[2], p[3]});
    return f;
}

std::string hex(const std::vector<std::uint8_t>& image, std::size_t at, std::size_t n) {
    std::string s;
    char buf[4];
    for (std::size_t i = 0; i < n; ++i) {
        std::snprintf(buf, sizeof buf, "%02x ", image[at + i]);
        s += buf;
    }
    return s;
}

class C3dSpecification : public ::testing::TestWithParam<c3d::Processor> {};

}  // namespace

// The reader decodes a DEC or MIPS file written by hand from the specification.
TEST_P(C3dSpecification, ReaderDecodesAHandBuiltFile) {
    const c3d::Processor proc = GetParam();
    const c3d::File f = c3d::parse(hand_built(proc), "hand-built.c3d");
    EXPECT_EQ(f.processor, proc);
    EXPECT_TRUE(f.float_data);
    EXPECT_EQ(f.point_scale, -1.0f);
    EXPECT_EQ(f.point_rate, 100.0);
    EXPECT_EQ(f.point_count, 2u);
    EXPECT_EQ(f.first_frame, 1u);
    EXPECT_EQ(f.frame_count, 2u);
    EXPECT_EQ(f.analog_per_frame, 0u);
    EXPECT_EQ(f.labels, (std::vector<std::string>{"LHEE", "RHEE"}));
    EXPECT_EQ(f.units, "mm");
    const c3d::Parameter* units = f.find("POINT", "UNITS");
    ASSERT_NE(units, nullptr);
    EXPECT_TRUE(units->locked);
    const c3d::Parameter* used = f.find("POINT", "USED");
    ASSERT_NE(used, nullptr);
    EXPECT_EQ(used->ints, (std::vector<std::int16_t>{2}));
    ASSERT_EQ(f.points.size(), 4u);
    for (std::size_t fr = 0; fr < 2; ++fr)
        for (std::size_t i = 0; i < 2; ++i) {
            const c3d::PointSample& s = f.at(fr, i);
            const float* want = kSpecPoints[fr][i];
            EXPECT_EQ(s.valid(), want[3] >= 0.0f) << "frame " << fr << " point " << i;
            if (!s.valid()) continue;
            EXPECT_EQ(s.x, want[0]) << "frame " << fr << " point " << i;
            EXPECT_EQ(s.y, want[1]) << "frame " << fr << " point " << i;
            EXPECT_EQ(s.z, want[2]) << "frame " << fr << " point " << i;
            EXPECT_EQ(s.residual, want[3]) << "frame " << fr << " point " << i;
        }
}

// The writer's bytes, literally: the header words, the parameter header and its first
// records, and the first point of the data, as the specification lays them out.
TEST_P(C3dSpecification, WriterBytesAreTheSpecifications) {
    const c3d::Processor proc = GetParam();
    const bool mips = proc == c3d::Processor::mips;
    const auto image = c3d::serialise(spec_file(), proc, true);
    ASSERT_EQ(image.size(), 3u * 512u);
    auto bytes = [](std::initializer_list<int> v) {
        std::vector<std::uint8_t> out;
        for (int x : v) out.push_back(static_cast<std::uint8_t>(x));
        return out;
    };
    auto expect_at = [&](std::size_t at, const std::vector<std::uint8_t>& want, const char* what) {
        EXPECT_EQ(hex(image, at, want.size()), hex(want, 0, want.size()))
            << what << " at byte " << at;
    };
    // Header words 1-12: block 2 + key, 2 points, no analog, frames 1-2, gap 0, scale -1.0,
    // data from block 3, no analog samples, 100 Hz.
    const auto header =
        mips ? bytes({0x02, 0x50, 0x00, 0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x02, 0x00, 0x00,
                      0xbf, 0x80, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x42, 0xc8, 0x00, 0x00})
             : bytes({0x02, 0x50, 0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x02, 0x00, 0x00, 0x00,
                      0x80, 0xc0, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0xc8, 0x43, 0x00, 0x00});
    expect_at(0, header, "header words 1-12");
    // Parameter header: reserved 0x01 0x50, one block, processor 85 (DEC) or 86 (MIPS).
    expect_at(512, bytes({0x01, 0x50, 0x01, mips ? 0x56 : 0x55}), "parameter header");
    // Group POINT (id 1, no description): offset 3 to the next record.
    expect_at(
        516,
        bytes({0x05, 0xff, 'P', 'O', 'I', 'N', 'T', mips ? 0x00 : 0x03, mips ? 0x03 : 0x00, 0x00}),
        "group POINT");
    // POINT:RATE, float 100.0: offset 9, type 4, no dimensions, the value, no description.
    const auto rate = mips ? bytes({0x42, 0xc8, 0x00, 0x00}) : bytes({0xc8, 0x43, 0x00, 0x00});
    auto rate_record =
        bytes({0x04, 0x01, 'R', 'A', 'T', 'E', mips ? 0x00 : 0x09, mips ? 0x09 : 0x00, 0x04, 0x00});
    rate_record.insert(rate_record.end(), rate.begin(), rate.end());
    rate_record.push_back(0x00);
    expect_at(526, rate_record, "parameter POINT:RATE");
    // POINT:SCALE, the scale factor -1.0 (float data), the next record.
    const auto scale = mips ? bytes({0xbf, 0x80, 0x00, 0x00}) : bytes({0x80, 0xc0, 0x00, 0x00});
    auto scale_record = bytes(
        {0x05, 0x01, 'S', 'C', 'A', 'L', 'E', mips ? 0x00 : 0x09, mips ? 0x09 : 0x00, 0x04, 0x00});
    scale_record.insert(scale_record.end(), scale.begin(), scale.end());
    scale_record.push_back(0x00);
    expect_at(541, scale_record, "parameter POINT:SCALE");
    // The first frame's two points, X Y Z residual each.
    std::vector<std::uint8_t> data;
    for (const auto& p : kSpecPoints[0])
        for (float v : p) {
            const auto b = spec_float(v, proc);
            data.insert(data.end(), b.begin(), b.end());
        }
    expect_at(1024, data, "frame 1");
    // And the reader reads the writer's file back to the same labels and values.
    const c3d::File g = c3d::parse(image, "written.c3d");
    EXPECT_EQ(g.labels, (std::vector<std::string>{"LHEE", "RHEE"}));
    EXPECT_EQ(g.units, "mm");
}

INSTANTIATE_TEST_SUITE_P(DecAndMips, C3dSpecification,
                         ::testing::Values(c3d::Processor::dec, c3d::Processor::mips),
                         [](const ::testing::TestParamInfo<c3d::Processor>& param_info) {
                             return std::string(c3d::processor_name(param_info.param));
                         });

TEST(C3dErrors, FileTooShort) {
    expect_error(std::vector<std::uint8_t>(100, 0), {"byte 100", "too short"});
}

TEST(C3dErrors, WrongHeaderKey) {
    auto image = qualisys_image();
    image[1] = 0x51;
    expect_error(image, {"byte 1", "not a C3D file"});
}

TEST(C3dErrors, ParameterSectionBeyondTheFile) {
    auto image = qualisys_image();
    image.resize(512);
    expect_error(image, {"byte 512", "beyond the end of the file"});
}

TEST(C3dErrors, UnknownProcessor) {
    auto image = qualisys_image();
    image[param_start(image) + 3] = 83;
    expect_error(image, {"byte 515", "unknown processor type 83"});
}

TEST(C3dErrors, BadParameterDataType) {
    auto image = qualisys_image();
    const std::size_t rec = record_offset(image, "USED");
    ASSERT_NE(rec, 0u);
    image[rec + 2 + 4 + 2] = 3;  // data type byte after name and offset
    expect_error(image, {"byte " + std::to_string(rec + 8), "'USED' has data type 3"});
}

TEST(C3dErrors, ParameterRecordPointsPastTheSection) {
    auto image = qualisys_image();
    const std::size_t rec = record_offset(image, "USED");
    image[rec + 6] = 0xff;
    image[rec + 7] = 0x7f;
    expect_error(image,
                 {"byte " + std::to_string(rec + 6), "'USED' points past the parameter section"});
}

TEST(C3dErrors, ParameterDataRunPastTheirRecord) {
    auto image = qualisys_image();
    const std::size_t rec = record_offset(image, "LABELS");
    ASSERT_NE(rec, 0u);
    image[rec + 2 + 6 + 2 + 1 + 1] = 255;  // second dimension: 255 labels cannot fit
    expect_error(image, {"'LABELS' data", "run past its record"});
}

TEST(C3dErrors, PointCountDisagreesWithHeader) {
    auto image = qualisys_image();
    image[2] = 54;
    expect_error(image, {"parameter POINT:USED is 55", "says 54"});
}

TEST(C3dErrors, MissingLabels) {
    auto image = qualisys_image();
    const std::size_t rec = record_offset(image, "LABELS");
    std::memcpy(&image[rec + 2], "LABELX", 6);
    expect_error(image, {"POINT:LABELS missing"});
}

TEST(C3dErrors, TruncatedData) {
    auto image = qualisys_image();
    const std::size_t data_start = (image[16] | (image[17] << 8)) - 1u;
    const std::size_t frame_bytes = (55u * 4u + 690u) * 4u;
    image.resize(data_start * 512u + 100u * frame_bytes + 7u);
    expect_error(image, {"byte " + std::to_string(image.size()), "frame 101 of 340 is incomplete"});
}

TEST(C3dErrors, MissingFileNamesIt) {
    try {
        (void)c3d::read("/nonexistent/x.c3d");
        ADD_FAILURE();
    } catch (const kinelog::host::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/x.c3d: cannot open"), std::string::npos);
    }
}
