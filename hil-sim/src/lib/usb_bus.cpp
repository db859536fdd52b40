#include "kinelog/sim/usb_bus.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace kinelog::sim {

namespace {

using Clock = std::chrono::steady_clock;

std::size_t pending_slot(const Urb& u) {
    if (u.type == UrbType::control || (u.endpoint & 0x0F) == 0) return 0;
    return (u.endpoint & 0x80) ? 2 : 1;
}

std::uint16_t setup_word(const std::uint8_t* s, int at) {
    return static_cast<std::uint16_t>(s[at] | (s[at + 1] << 8));
}

// A NAKed token is retried after letting the firmware's main loop run once, a few times
// per frame: like a host controller, the bus revisits a NAKing endpoint within the frame.
constexpr int kNakRetriesPerFrame = 4;

}  // namespace

UsbBus::UsbBus(SimUsbLogger& logger, BusOptions options) : logger_(logger), options_(options) {}

UsbBus::~UsbBus() { stop(); }

std::uint64_t UsbBus::now_us() const {
    if (options_.frame_clock) return frame_us_;
    const auto ns = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
            .count());
    return (ns - start_ns_) / 1000;
}

void UsbBus::step_device() {
    const std::uint64_t t = now_us();
    logger_.controller().set_bus_time_us(t);
    logger_.step(t);
}

void UsbBus::wait_for_device() {
    const std::uint64_t busy = logger_.busy_until_us();
    const std::uint64_t now = now_us();
    if (busy <= now) return;
    if (options_.frame_clock)
        frame_us_ = busy;
    else
        std::this_thread::sleep_for(std::chrono::microseconds(busy - now));
}

void UsbBus::start() {
    // Bus time is the logger's virtual time: it goes on from where the logger's clock is.
    const std::uint64_t logger_us = logger_.clock().now_us();
    start_ns_ = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                               Clock::now().time_since_epoch())
                                               .count()) -
                logger_us * 1000;
    frame_us_ = logger_us;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        enumerate_locked();
    }
    if (options_.frame_clock) return;
    running_ = true;
    thread_ = std::thread([this] { run(); });
}

void UsbBus::run_frames(std::uint64_t count) {
    for (std::uint64_t i = 0; i < count; ++i) {
        one_frame();
        frame_us_ += 1000;
    }
}

void UsbBus::stop() {
    if (!running_.exchange(false)) return;
    work_cv_.notify_all();
    if (thread_.joinable()) thread_.join();
}

void UsbBus::enumerate_locked() {
    UsbControllerModel& c = logger_.controller();
    step_device();
    if (!c.connected()) throw std::runtime_error("simulated logger did not connect to the bus");
    c.bus_reset();
    step_device();
    // What a host does (USB 2.0 9.1.2): the device descriptor at address 0, an address,
    // the configuration descriptor, then the configuration.
    std::array<std::uint8_t, 18> device{};
    if (control_locked({0x80, 0x06, 0x00, 0x01, 0, 0, 18, 0}, device.data(), 18) != 0)
        throw std::runtime_error("simulated logger: GET_DESCRIPTOR(device) failed");
    if (control_locked({0x00, 0x05, kBusDeviceAddress, 0, 0, 0, 0, 0}, nullptr, 0) != 0 ||
        c.address() != kBusDeviceAddress)
        throw std::runtime_error("simulated logger: SET_ADDRESS failed");
    std::array<std::uint8_t, 9> head{};
    if (control_locked({0x80, 0x06, 0x00, 0x02, 0, 0, 9, 0}, head.data(), 9) != 0)
        throw std::runtime_error("simulated logger: GET_DESCRIPTOR(configuration) failed");
    const int total = head[2] | (head[3] << 8);
    std::vector<std::uint8_t> config(static_cast<std::size_t>(total));
    if (control_locked({0x80, 0x06, 0x00, 0x02, 0, 0, static_cast<std::uint8_t>(total & 0xFF),
                        static_cast<std::uint8_t>(total >> 8)},
                       config.data(), total) != 0)
        throw std::runtime_error("simulated logger: GET_DESCRIPTOR(configuration) failed");
    if (control_locked({0x00, 0x09, 1, 0, 0, 0, 0, 0}, nullptr, 0) != 0)
        throw std::runtime_error("simulated logger: SET_CONFIGURATION failed");
    descriptors_.assign(device.begin(), device.end());
    descriptors_.insert(descriptors_.end(), config.begin(), config.end());
}

int UsbBus::control_locked(const std::array<std::uint8_t, 8>& setup, std::uint8_t* data,
                           int length) {
    // Outside the frame clock (enumeration, kernel-issued requests): run the control
    // transfer to its end, bounded so that a device that never answers fails instead
    // of hanging the bus.
    std::vector<std::uint8_t> buf(8 + static_cast<std::size_t>(length));
    std::memcpy(buf.data(), setup.data(), 8);
    if (data != nullptr && length > 0 && (setup[0] & 0x80) == 0)
        std::memcpy(buf.data() + 8, data, static_cast<std::size_t>(length));
    Urb u;
    u.type = UrbType::control;
    u.buffer = buf.data();
    u.length = 8 + length;
    for (int pass = 0; pass < 2000; ++pass) {
        int budget = kControlPacketsPerFrame;
        if (advance_control(u, budget)) {
            if (data != nullptr && length > 0 && (setup[0] & 0x80) != 0)
                std::memcpy(data, buf.data() + 8, static_cast<std::size_t>(u.actual_length));
            return u.status;
        }
        wait_for_device();
        step_device();
    }
    return -ETIMEDOUT;
}

bool UsbBus::advance_control(Urb& u, int& budget) {
    UsbControllerModel& c = logger_.controller();
    const std::uint8_t* setup = u.buffer;
    const bool to_host = (setup[0] & 0x80) != 0;
    const int wlength = std::min<int>(setup_word(setup, 6), u.length - 8);
    std::array<std::uint8_t, 64> packet{};
    int naks = 0;
    while (budget > 0) {
        if (u.stage == 0) {
            std::array<std::uint8_t, 8> s{};
            std::memcpy(s.data(), setup, 8);
            c.setup(s);
            --budget;
            u.stage = wlength > 0 ? 1 : 2;
            step_device();
            continue;
        }
        Handshake h;
        if (u.stage == 1) {  // data stage
            if (to_host) {
                std::size_t n = 0;
                h = c.in_token(0, packet, n);
                if (h == Handshake::ack) {
                    const int room = wlength - u.done;
                    const int copy = std::min<int>(static_cast<int>(n), room);
                    std::memcpy(u.buffer + 8 + u.done, packet.data(),
                                static_cast<std::size_t>(copy));
                    u.done += copy;
                    if (n < 64 || u.done >= wlength) u.stage = 2;
                }
            } else {
                const int n = std::min(64, wlength - u.done);
                h = c.out_token(0, std::span<const std::uint8_t>(u.buffer + 8 + u.done,
                                                                 static_cast<std::size_t>(n)));
                if (h == Handshake::ack) {
                    u.done += n;
                    if (n < 64 || u.done >= wlength) u.stage = 2;
                }
            }
        } else {  // status stage, opposite direction, zero length
            if (to_host && wlength > 0) {
                h = c.out_token(0, {});
            } else {
                std::size_t n = 0;
                h = c.in_token(0, packet, n);
            }
            if (h == Handshake::ack) {
                --budget;
                u.actual_length = u.done;
                u.status = 0;
                step_device();
                return true;
            }
        }
        if (h == Handshake::stall) {
            u.actual_length = u.done;
            u.status = -EPIPE;
            return true;
        }
        if (h == Handshake::nak) {
            if (++naks > kNakRetriesPerFrame) return false;
            step_device();
            continue;
        }
        --budget;
    }
    return false;
}

bool UsbBus::advance_bulk(Urb& u, int& budget) {
    UsbControllerModel& c = logger_.controller();
    const std::uint8_t ep = u.endpoint;
    std::array<std::uint8_t, 64> packet{};
    int naks = 0;
    while (budget > 0 && !unplugged_) {
        Handshake h;
        if (ep & 0x80) {
            std::size_t n = 0;
            h = c.in_token(ep & 0x0F, packet, n);
            if (h == Handshake::ack) {
                --budget;
                ++stats_.bulk_packets;
                if (u.done + static_cast<int>(n) > u.length) {
                    u.status = -EOVERFLOW;  // babble: more than the buffer holds
                    u.actual_length = u.done;
                    return true;
                }
                std::memcpy(u.buffer + u.done, packet.data(), n);
                u.done += static_cast<int>(n);
                stats_.bulk_in_bytes += n;
                if (options_.unplug_after_in_bytes != 0 &&
                    stats_.bulk_in_bytes >= options_.unplug_after_in_bytes) {
                    unplug_locked();
                    return false;  // every URB was given back by the unplug
                }
                if (n < 64 || u.done >= u.length) {
                    u.actual_length = u.done;
                    u.status = 0;
                    return true;
                }
                continue;
            }
        } else {
            const int n = std::min(64, u.length - u.done);
            const bool zlp_due = n == 0;  // an empty URB, or the ZLP after a full packet
            h = c.out_token(
                ep, std::span<const std::uint8_t>(u.buffer + u.done, static_cast<std::size_t>(n)));
            if (h == Handshake::ack) {
                --budget;
                ++stats_.bulk_packets;
                u.done += n;
                const bool ends = n < 64 || zlp_due ||
                                  (u.done >= u.length && !(u.zero_packet && u.length % 64 == 0));
                if (ends) {
                    u.actual_length = u.done;
                    u.status = 0;
                    return true;
                }
                continue;
            }
        }
        if (h == Handshake::stall) {
            u.actual_length = u.done;
            u.status = -EPIPE;
            return true;
        }
        ++stats_.naks;
        if (++naks > kNakRetriesPerFrame) return false;
        step_device();
    }
    return false;
}

void UsbBus::complete(std::shared_ptr<Urb> urb, std::deque<std::shared_ptr<Urb>>& from) {
    for (auto it = from.begin(); it != from.end(); ++it)
        if (*it == urb) {
            from.erase(it);
            break;
        }
    completed_.push_back(std::move(urb));
}

void UsbBus::frame(int& bulk_budget, int& control_budget) {
    step_device();
    if (unplugged_) return;
    auto& control = pending_[0];
    while (!control.empty() && control_budget > 0) {
        auto u = control.front();
        if (!advance_control(*u, control_budget)) break;
        complete(u, control);
    }
    // Bulk endpoints round robin, each URB of an endpoint in order.
    bool progress = true;
    while (bulk_budget > 0 && progress && !unplugged_) {
        progress = false;
        for (std::size_t s = 1; s < pending_.size() && !unplugged_; ++s) {
            auto& q = pending_[s];
            if (q.empty() || bulk_budget <= 0) continue;
            auto u = q.front();
            const int before = bulk_budget;
            if (advance_bulk(*u, bulk_budget)) {
                if (!unplugged_) complete(u, q);
                progress = true;
            } else if (bulk_budget != before) {
                progress = true;
            }
        }
    }
}

void UsbBus::one_frame() {
    bool any = false;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        int bulk = kBulkPacketsPerFrame;
        int control = kControlPacketsPerFrame;
        const std::size_t done_before = completed_.size();
        frame(bulk, control);
        const auto used = static_cast<std::uint64_t>(kBulkPacketsPerFrame - bulk);
        if (used > stats_.busiest_frame_packets) stats_.busiest_frame_packets = used;
        ++stats_.frames;
        any = completed_.size() != done_before;
    }
    if (any) completed_cv_.notify_all();
}

void UsbBus::run() {
    const auto t0 = Clock::now();
    std::uint64_t frame_no = 0;
    while (running_) {
        one_frame();
        // The next frame starts on the next millisecond boundary; a frame the thread
        // slept through is lost bandwidth, as on a real bus.
        ++frame_no;
        const auto elapsed = Clock::now() - t0;
        const auto current = static_cast<std::uint64_t>(
            std::chrono::duration_cast<std::chrono::milliseconds>(elapsed).count());
        if (current > frame_no) frame_no = current;
        std::unique_lock<std::mutex> lock(mutex_);
        work_cv_.wait_until(lock, t0 + std::chrono::milliseconds(frame_no),
                            [this] { return !running_; });
    }
}

int UsbBus::submit(std::shared_ptr<Urb> urb) {
    if (!urb || urb->length < 0 || (urb->length > 0 && urb->buffer == nullptr)) return -EINVAL;
    if (urb->type == UrbType::control && urb->length < 8) return -EINVAL;
    std::lock_guard<std::mutex> lock(mutex_);
    if (unplugged_) return -ENODEV;
    urb->stage = 0;
    urb->done = 0;
    urb->actual_length = 0;
    urb->status = 0;
    pending_[pending_slot(*urb)].push_back(std::move(urb));
    return 0;
}

std::shared_ptr<Urb> UsbBus::reap(std::uint32_t wait_us) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (completed_.empty() && wait_us > 0)
        completed_cv_.wait_for(lock, std::chrono::microseconds(wait_us),
                               [this] { return !completed_.empty(); });
    if (completed_.empty()) return nullptr;
    auto u = completed_.front();
    completed_.pop_front();
    return u;
}

bool UsbBus::has_completed_after_unplug() {
    std::lock_guard<std::mutex> lock(mutex_);
    return !completed_.empty();
}

bool UsbBus::discard(std::uint64_t cookie) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& q : pending_)
        for (auto it = q.begin(); it != q.end(); ++it)
            if ((*it)->cookie == cookie) {
                auto u = *it;
                q.erase(it);
                u->status = -ENOENT;
                u->actual_length = u->done;
                completed_.push_back(u);
                completed_cv_.notify_all();
                return true;
            }
    return false;
}

int UsbBus::control(const std::array<std::uint8_t, 8>& setup, std::uint8_t* data, int length) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (unplugged_) return -ENODEV;
    return control_locked(setup, data, length);
}

int UsbBus::reset() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (unplugged_) return -ENODEV;
    for (auto& q : pending_) {
        while (!q.empty()) {
            auto u = q.front();
            q.pop_front();
            u->status = -ENOENT;
            completed_.push_back(u);
        }
    }
    try {
        enumerate_locked();
    } catch (const std::exception&) {
        return -EIO;
    }
    completed_cv_.notify_all();
    return 0;
}

void UsbBus::unplug() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        unplug_locked();
    }
    completed_cv_.notify_all();
}

void UsbBus::unplug_locked() {
    if (unplugged_.exchange(true)) return;
    logger_.controller().detach();
    step_device();
    // The host controller gives every URB in flight back as the kernel does when a
    // device disappears.
    for (auto& q : pending_) {
        while (!q.empty()) {
            auto u = q.front();
            q.pop_front();
            u->status = -ESHUTDOWN;
            u->actual_length = u->done;
            completed_.push_back(u);
        }
    }
}

BusStats UsbBus::stats() {
    std::lock_guard<std::mutex> lock(mutex_);
    return stats_;
}

}  // namespace kinelog::sim
