#include "kinelog/sim/usb_logger.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "kinelog/logfmt.hpp"
#include "kinelog/version.hpp"

namespace kinelog::sim {

using protocol::Status;

namespace {

Status to_status(fw::FlashStatus s) {
    switch (s) {
        case fw::FlashStatus::ok: return Status::ok;
        case fw::FlashStatus::busy: return Status::busy;
        case fw::FlashStatus::bad_address: return Status::out_of_range;
        default: return Status::io_error;
    }
}

}  // namespace

LoggerServices::LoggerServices(fw::Flash& flash, const VirtualClock& clock,
                               const fw::FlashInfo& info)
    : flash_(flash), clock_(clock), info_(info) {
    config_.geometry = {1000, 2500, 1000, 2500};
}

void LoggerServices::rescan() {
    struct Found {
        std::uint32_t sequence;
        std::uint32_t address;
    };
    std::map<std::uint32_t, std::vector<Found>> by_session;
    std::array<std::uint8_t, logfmt::kSectorHeaderSize> raw{};
    for (std::uint32_t a = 0; a + logfmt::kSectorSize <= info_.size_bytes; a += logfmt::kSectorSize) {
        if (flash_.read(a, raw.data(), raw.size()) != fw::FlashStatus::ok) continue;
        logfmt::SectorHeader h{};
        if (logfmt::decode_sector_header(raw.data(), h) != logfmt::HeaderStatus::valid) continue;
        by_session[h.session_id].push_back({h.sequence, a});
    }
    struct Indexed {
        protocol::SessionInfo info;
        std::uint32_t first_sequence;
        std::vector<std::uint32_t> sectors;
    };
    std::vector<Indexed> list;
    for (auto& [id, found] : by_session) {
        std::sort(found.begin(), found.end(),
                  [](const Found& x, const Found& y) { return x.sequence < y.sequence; });
        Indexed s;
        s.info.id = id;
        s.info.log_offset = found.front().address;
        s.info.length = static_cast<std::uint32_t>(found.size() * logfmt::kSectorSize);
        s.first_sequence = found.front().sequence;
        for (const Found& f : found) s.sectors.push_back(f.address);
        // The start record follows the first sector's header when the session's start
        // is still in the ring.
        std::array<std::uint8_t, logfmt::kSessionStartRecordSize> rec{};
        if (flash_.read(s.info.log_offset + logfmt::kSectorHeaderSize, rec.data(), rec.size()) ==
                fw::FlashStatus::ok &&
            rec[0] == static_cast<std::uint8_t>(logfmt::RecordType::session_start)) {
            logfmt::SessionStart st{};
            logfmt::decode_session_start(rec.data() + logfmt::kRecordHeaderSize, st);
            s.info.start_unix_ms =
                static_cast<std::int64_t>(st.rtc_start_unix_s) * 1000 + st.rtc_start_ms;
        }
        list.push_back(std::move(s));
    }
    std::sort(list.begin(), list.end(), [](const Indexed& x, const Indexed& y) {
        return x.first_sequence < y.first_sequence;
    });
    sessions_.clear();
    session_sectors_.clear();
    for (Indexed& s : list) {
        sessions_.push_back(s.info);
        session_sectors_.push_back(std::move(s.sectors));
    }
}

protocol::Identity LoggerServices::identity() {
    protocol::Identity id;
    id.firmware_major = kVersionMajor;
    id.firmware_minor = kVersionMinor;
    id.firmware_patch = kVersionPatch;
    id.log_format_version = logfmt::kFormatVersion;
    id.board_id = protocol::kBoardIdKl1;
    id.flash_manufacturer = info_.jedec_manufacturer;
    id.flash_device = info_.jedec_device;
    id.flash_size = info_.size_bytes;
    id.battery_mv = 3900;  // the simulated cell sits at its nominal charge
    id.battery_percent = 80;
    id.state = recording_ ? protocol::DeviceState::recording
               : erase_.active ? protocol::DeviceState::erasing
                               : protocol::DeviceState::idle;
    const auto serial = fw::usb::serial_number(kSimUniqueId);
    std::memcpy(id.serial.data(), serial.data(), serial.size());
    return id;
}

bool LoggerServices::time_ms(std::int64_t& out) {
    if (!clock_set_) return false;
    out = static_cast<std::int64_t>(clock_.now_us() / 1000) + clock_offset_ms_;
    return true;
}

Status LoggerServices::set_time_ms(std::int64_t unix_ms) {
    clock_offset_ms_ = unix_ms - static_cast<std::int64_t>(clock_.now_us() / 1000);
    clock_set_ = true;
    return Status::ok;
}

Status LoggerServices::set_config(const protocol::Config& config) {
    config_ = config;
    return Status::ok;
}

Status LoggerServices::start_recording() {
    recording_ = true;
    return Status::ok;
}

Status LoggerServices::stop_recording() {
    recording_ = false;
    return Status::ok;
}

std::uint16_t LoggerServices::session_count() {
    return static_cast<std::uint16_t>(std::min<std::size_t>(sessions_.size(), 0xFFFF));
}

bool LoggerServices::session(std::uint16_t index, protocol::SessionInfo& out) {
    if (index >= sessions_.size()) return false;
    out = sessions_[index];
    return true;
}

Status LoggerServices::read_log(std::uint32_t offset, std::uint8_t* out, std::size_t length) {
    return to_status(flash_.read(offset, out, length));
}

Status LoggerServices::start_erase(const protocol::EraseRequest& request,
                                   std::uint32_t& total_sectors) {
    erase_ = Erase{};
    if (request.mode == protocol::EraseMode::all) {
        // Only sectors holding something: a blank check (1.6 ms of SPI reading per sector)
        // is far cheaper than an erase (45 ms typical), and it spares the wear.
        std::array<std::uint8_t, logfmt::kSectorSize> buf{};
        for (std::uint32_t a = 0; a < info_.size_bytes; a += logfmt::kSectorSize) {
            if (flash_.read(a, buf.data(), buf.size()) != fw::FlashStatus::ok) return Status::busy;
            if (!logfmt::is_erased(buf.data(), buf.size())) erase_.sectors.push_back(a);
        }
    } else {
        std::size_t last = sessions_.size();
        for (std::size_t i = 0; i < sessions_.size(); ++i)
            if (sessions_[i].id == request.session_id) last = i;
        if (last == sessions_.size()) return Status::out_of_range;
        for (std::size_t i = 0; i <= last; ++i)
            erase_.sectors.insert(erase_.sectors.end(), session_sectors_[i].begin(),
                                  session_sectors_[i].end());
    }
    erase_.active = true;
    total_sectors = static_cast<std::uint32_t>(erase_.sectors.size());
    return Status::ok;
}

Status LoggerServices::poll_erase(std::uint32_t& done_sectors, bool& finished) {
    done_sectors = static_cast<std::uint32_t>(erase_.next);
    finished = false;
    if (!erase_.active) {
        finished = true;
        return erase_.error;
    }
    if (erase_.started) {
        const fw::FlashStatus s = flash_.poll();
        if (s == fw::FlashStatus::busy) return Status::busy;
        erase_.started = false;
        if (s != fw::FlashStatus::ok) {
            erase_.active = false;
            erase_.error = Status::io_error;
            return erase_.error;
        }
        ++erase_.next;
        done_sectors = static_cast<std::uint32_t>(erase_.next);
    }
    if (erase_.next >= erase_.sectors.size()) {
        erase_.active = false;
        finished = true;
        rescan();
        return Status::ok;
    }
    const fw::FlashStatus s = flash_.start_erase_sector(erase_.sectors[erase_.next]);
    if (s == fw::FlashStatus::busy) return Status::busy;
    if (s != fw::FlashStatus::ok) {
        erase_.active = false;
        erase_.error = Status::io_error;
        return erase_.error;
    }
    erase_.started = true;
    return Status::ok;
}

void LoggerServices::set_live(bool on) {
    live_ = on;
    live_next_us_ = clock_.now_us();
    live_index_ = 0;
}

void LoggerServices::take_live(protocol::LiveBatch& batch) {
    batch.count = 0;
    if (!live_) return;
    // The board at rest, strapped to a standing subject: tangential accelerometers see
    // no specific force, radial ones 1 g along the segment, gyros no rate. Codes follow
    // the front end of board-kl1 (V = 1.65 V + S x input, 12 bits over 3.3 V), plus
    // the 1 mV rms noise as a small deterministic ripple.
    constexpr std::uint64_t kPeriodUs = 10'000;  // 100 Hz
    while (live_next_us_ <= clock_.now_us() && batch.count < protocol::kLiveMaxSamples) {
        auto& s = batch.samples[batch.count];
        for (std::size_t c = 0; c < protocol::kLiveChannels; ++c) {
            const std::size_t k = c % 5;
            const double volts = 1.65 + (k == 1 || k == 3 ? 0.0275 * 9.81 : 0.0) +
                                 0.001 * std::sin(0.7 * static_cast<double>(live_index_ + c));
            s[c] = static_cast<std::uint16_t>(std::lround(volts / 3.3 * 4095.0));
        }
        if (batch.count == 0) batch.first_index = live_index_;
        ++batch.count;
        ++live_index_;
        live_next_us_ += kPeriodUs;
    }
}

// --- the logger ---------------------------------------------------------------------------

SimUsbLogger::SimUsbLogger(const NorChipType& chip_type)
    : chip_(std::make_unique<NorFlashChip>(chip_type, clock_, NorTiming::typical, 1)),
      flash_(std::make_unique<SimFlash>(*chip_, clock_)),
      services_([this] {
          flash_->init(info_);
          return std::make_unique<LoggerServices>(*flash_, clock_, info_);
      }()),
      device_(controller_, kSimUniqueId),
      link_(device_, *services_) {
    device_.start();
}

void SimUsbLogger::load_image(const std::filesystem::path& path) {
    chip_->load_image(path);
    services_->rescan();
}

void SimUsbLogger::step(std::uint64_t now_us) {
    clock_.advance_to(now_us);
    device_.task();
    link_.task(static_cast<std::uint32_t>(now_us / 1000));
    device_.task();
}

}  // namespace kinelog::sim
