// kinelog-sim attach: plugs a simulated logger (the firmware's USB stack serving a flash
// image) into an emulated USB bus and runs a program that sees it through the real
// libusb (under the umockdev preload).
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "kinelog/sim/umockdev_bridge.hpp"
#include "kinelog/sim/usb_bus.hpp"
#include "kinelog/sim/usb_logger.hpp"
#include "verb.hpp"

namespace {

int run_attach(int argc, char** argv) {
    CLI::App app{
        "Plug a simulated KL-1 logger into an emulated USB bus and run COMMAND against it.\n"
        "COMMAND runs under the umockdev preload (umockdev-wrapper) with UMOCKDEV_DIR set,\n"
        "so the unmodified libusb in it sees the logger at bus 1, address 2. Without a\n"
        "COMMAND the logger stays attached until interrupted, and the UMOCKDEV_DIR to use\n"
        "with `umockdev-wrapper` from another shell is printed.\n"
        "Exit status: COMMAND's, or 1 if the logger could not be attached.",
        "kinelog-sim attach"};
    std::string image;
    std::string chip_name = "w25q128jv";
    std::uint64_t unplug_after = 0;
    bool write_back = false;
    bool stats = false;
    std::vector<std::string> command;
    app.add_option("--image", image,
                   "flash image the logger serves (exactly the chip's size); without it the "
                   "chip starts erased");
    app.add_option("--chip", chip_name, "flash chip: w25q128jv (16 MiB) or w25q01jv (128 MiB)")
        ->capture_default_str();
    app.add_option("--unplug-after-bytes", unplug_after,
                   "pull the cable once this many bulk IN bytes went to the host (0: never)")
        ->capture_default_str();
    app.add_flag("--write-back", write_back,
                 "save the flash to --image when COMMAND ends (keeps erases and recordings)");
    app.add_flag("--stats", stats, "print bus statistics (frames, packets, bytes) at the end");
    app.add_option("command", command, "the program to run and its arguments (after --)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }

    try {
        const auto type = kinelog::sim::nor_chip_by_name(chip_name);
        if (!type) {
            std::fprintf(stderr, "kinelog-sim attach: unknown chip '%s'\n", chip_name.c_str());
            return 2;
        }
        kinelog::sim::SimUsbLogger logger(*type);
        if (!image.empty()) {
            if (!std::filesystem::exists(image)) {
                std::fprintf(stderr, "%s: no such image file\n", image.c_str());
                return 1;
            }
            logger.load_image(image);
        }
        kinelog::sim::BusOptions options;
        options.unplug_after_in_bytes = unplug_after;
        kinelog::sim::UsbBus bus(logger, options);
        bus.start();
        kinelog::sim::UmockdevBridge bridge(bus);

        int status = 0;
        if (command.empty()) {
            std::printf("UMOCKDEV_DIR=%s\n", bridge.root_dir().c_str());
            std::fflush(stdout);
            while (true) {
                if (bus.unplugged()) bridge.remove_device();
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
            }
        }
        const pid_t child = fork();
        if (child < 0) {
            std::perror("kinelog-sim attach: fork");
            return 1;
        }
        if (child == 0) {
            std::vector<char*> args;
            std::string wrapper = "umockdev-wrapper";
            args.push_back(wrapper.data());
            for (std::string& a : command) args.push_back(a.data());
            args.push_back(nullptr);
            execvp(args[0], args.data());
            std::perror("kinelog-sim attach: umockdev-wrapper");
            _exit(127);
        }
        while (true) {
            int wstatus = 0;
            const pid_t r = waitpid(child, &wstatus, WNOHANG);
            if (r == child) {
                status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
                break;
            }
            if (bus.unplugged()) bridge.remove_device();
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        bus.stop();
        if (stats) {
            const kinelog::sim::BusStats s = bus.stats();
            std::fprintf(stderr,
                         "bus: %llu frames, %llu bulk packets, %llu bulk IN bytes, %llu NAKs, "
                         "busiest frame %llu packets\n",
                         static_cast<unsigned long long>(s.frames),
                         static_cast<unsigned long long>(s.bulk_packets),
                         static_cast<unsigned long long>(s.bulk_in_bytes),
                         static_cast<unsigned long long>(s.naks),
                         static_cast<unsigned long long>(s.busiest_frame_packets));
        }
        if (write_back && !image.empty()) logger.chip().save_image(image);
        return status;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "kinelog-sim attach: %s\n", e.what());
        return 1;
    }
}

}  // namespace

KINELOG_VERB("attach", "plug a simulated logger into an emulated USB bus and run a program",
             run_attach);
