#include "kinelog/sim/adc_dump.hpp"

#include <charconv>
#include <cstdio>

#include "kinelog/host/input_error.hpp"
#include "kinelog/sampling.hpp"

namespace kinelog::sim {

AdcDumpWriter::AdcDumpWriter(const std::string& path) : path_(path), out_(path, std::ios::trunc) {
    if (!out_) {
        throw host::InputError(path, 0, 0, "cannot write the ADC dump");
    }
    out_ << "run,block,queued,first_trigger_us";
    for (std::uint32_t s = 0; s < sampling::kOversampling; ++s) {
        for (std::uint32_t c = 0; c < sampling::kChannelCount; ++c) {
            out_ << ",s" << s << '.' << sampling::kChannelNames[c];
        }
    }
    out_ << '\n';
}

void AdcDumpWriter::write(std::uint32_t run, const fw::AdcBlock& block, bool queued) {
    char buf[32];
    line_.clear();
    auto append = [&](std::uint64_t v) {
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        line_.append(buf, r.ptr);
    };
    append(run);
    line_ += ',';
    append(block.sequence);
    line_ += queued ? ",1," : ",0,";
    append(block.first_trigger_us);
    for (std::uint16_t code : block.raw) {
        line_ += ',';
        append(code);
    }
    line_ += '\n';
    out_ << line_;
}

void AdcDumpWriter::close() {
    out_.close();
    if (!out_) {
        throw host::InputError(path_, 0, 0, "writing the ADC dump failed");
    }
}

std::vector<AdcDumpRow> read_adc_dump(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
        throw host::InputError(path, 0, 0, "cannot open the ADC dump");
    }
    std::vector<AdcDumpRow> rows;
    std::string line;
    std::size_t line_no = 0;
    if (!std::getline(in, line) || !line.starts_with("run,block,queued,first_trigger_us")) {
        throw host::InputError(path, 1, 1, "not an ADC dump (header)");
    }
    ++line_no;
    while (std::getline(in, line)) {
        ++line_no;
        AdcDumpRow row;
        const char* p = line.data();
        const char* end = line.data() + line.size();
        std::size_t field = 0;
        auto next = [&](std::uint64_t& v) {
            const auto r = std::from_chars(p, end, v);
            if (r.ec != std::errc{}) {
                throw host::InputError(path, line_no, static_cast<std::size_t>(p - line.data()) + 1,
                                       "expected a number");
            }
            p = r.ptr;
            ++field;
            if (p < end && *p == ',') {
                ++p;
            }
        };
        std::uint64_t v = 0;
        next(v);
        row.run = static_cast<std::uint32_t>(v);
        next(v);
        row.block = static_cast<std::uint32_t>(v);
        next(v);
        row.queued = v != 0;
        next(row.first_trigger_us);
        for (auto& code : row.codes) {
            next(v);
            code = static_cast<std::uint16_t>(v);
        }
        if (p != end) {
            throw host::InputError(path, line_no, static_cast<std::size_t>(p - line.data()) + 1,
                                   "extra fields");
        }
        rows.push_back(row);
    }
    return rows;
}

}  // namespace kinelog::sim
