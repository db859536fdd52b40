// kinelog-sim attach: plugs a simulated logger (the whole firmware application: recorder,
// log writer on the strict NOR model, the capture replayed through the ADC model, and
// its USB stack) into an emulated USB bus and runs a program that sees it through the
// real libusb (under the umockdev preload). Virtual time runs at real time.
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "kinelog/host/capture_csv.hpp"
#include "kinelog/host/input_error.hpp"
#include "kinelog/sim/logger_gpio.hpp"
#include "kinelog/sim/umockdev_bridge.hpp"
#include "kinelog/sim/usb_bus.hpp"
#include "kinelog/sim/usb_logger.hpp"
#include "usage_exit.hpp"
#include "verb.hpp"

namespace {

int run_attach(int argc, char** argv) {
    CLI::App app{
        "Plug a simulated KL-1 logger into an emulated USB bus and run COMMAND against it.\n"
        "The logger runs its firmware application in virtual time locked to real time: it\n"
        "records what --capture makes its sensors see when started by a button press\n"
        "(--press) or over USB (`kinelog start`), into the flash chip (--image).\n"
        "COMMAND runs under the umockdev preload (umockdev-wrapper) with UMOCKDEV_DIR set,\n"
        "so the unmodified libusb in it sees the logger at bus 1, address 2. Without a\n"
        "COMMAND the logger stays attached until interrupted, and the UMOCKDEV_DIR to use\n"
        "with `umockdev-wrapper` from another shell is printed.\n"
        "With --gpiochip NAME the same testbed also holds an emulated gpiochip /dev/NAME\n"
        "whose lines are wired to the logger as a HIL bench wires a real one (docs/bench.md):\n"
        "KL1_SYNC (offset 0) drives the SYNC input, KL1_BUTTON (1) the button (low =\n"
        "pressed); KL1_VBUS_EN (2) exists but is not connected (the cable stays in), and\n"
        "there is no KL1_NRST. So `kinelog-sim bench --real` runs in COMMAND, and\n"
        "`kinelog trigger --chip NAME --line KL1_SYNC` in COMMAND sends sync pulses into\n"
        "the recording through the real libgpiod (one line user at a time).\n"
        "Exit status: COMMAND's, or 1 if the logger could not be attached.",
        "kinelog-sim attach"};
    std::string image;
    std::string chip_name = "w25q128jv";
    std::uint64_t unplug_after = 0;
    bool write_back = false;
    bool stats = false;
    std::string capture_path;
    std::vector<double> presses;
    std::vector<std::string> command;
    std::string gpiochip;
    std::string gpio_log;
    app.add_option("--image", image,
                   "flash image the logger boots with (exactly the chip's size; the boot "
                   "recovers the log from it); without it the chip starts erased");
    app.add_option("--chip", chip_name, "flash chip: w25q128jv (16 MiB) or w25q01jv (128 MiB)")
        ->capture_default_str();
    app.add_option("--unplug-after-bytes", unplug_after,
                   "pull the cable once this many bulk IN bytes went to the host (0: never)")
        ->capture_default_str();
    app.add_option("--capture", capture_path,
                   "capture CSV the sensors see from the moment the logger is plugged in, "
                   "looped (e.g. from `kinelog-sim walk`); default: a synthetic 60 s capture");
    app.add_option("--press", presses,
                   "button press at this many seconds after plugging in (repeatable; a press "
                   "starts or stops a recording)")
        ->expected(1)
        ->take_all();
    app.add_flag("--write-back", write_back,
                 "save the flash to --image when COMMAND ends (keeps erases and recordings; "
                 "the image is created if missing)");
    app.add_option("--gpiochip", gpiochip,
                   "also plug an emulated gpiochip of this name (e.g. gpiochip0) wired to the "
                   "logger's SYNC input and button (see above); default: none");
    app.add_option("--gpio-log", gpio_log,
                   "with --gpiochip: write every change of its lines when COMMAND ends, as CSV "
                   "time_s,line,level on the logger's virtual clock (seconds from plugging in)");
    app.add_flag("--stats", stats, "print bus statistics (frames, packets, bytes) at the end");
    // COMMAND is everything after the first `--`, split off before parsing: CLI11 lets a
    // repeatable option just before `--` eat the separator, and COMMAND's own options
    // would then be taken for attach's.
    std::vector<std::string> stray;
    app.add_option("command", stray, "the program to run and its arguments (after --)");
    int own_argc = argc;
    for (int i = 1; i < argc; ++i) {
        if (std::string(argv[i]) == "--") {
            own_argc = i;
            for (int k = i + 1; k < argc; ++k) command.emplace_back(argv[k]);
            break;
        }
    }
    try {
        app.parse(own_argc, argv);
    } catch (const CLI::ParseError& e) {
        return kinelog::cli::usage_exit(app, e);
    }
    if (!gpio_log.empty() && gpiochip.empty()) {
        std::fprintf(stderr, "kinelog-sim attach: --gpio-log needs --gpiochip\n");
        return 2;
    }
    if (!gpiochip.empty() && (gpiochip.find('/') != std::string::npos || gpiochip.size() > 31)) {
        std::fprintf(stderr, "kinelog-sim attach: --gpiochip %s: a device name such as gpiochip0\n",
                     gpiochip.c_str());
        return 2;
    }
    if (!stray.empty()) {
        std::fprintf(stderr, "kinelog-sim attach: put the command after --\n");
        return 2;
    }

    try {
        const auto type = kinelog::sim::nor_chip_by_name(chip_name);
        if (!type) {
            std::fprintf(stderr, "kinelog-sim attach: unknown chip '%s'\n", chip_name.c_str());
            return 2;
        }
        kinelog::sim::SimUsbLoggerOptions logger_options;
        logger_options.chip = *type;
        if (!capture_path.empty()) {
            logger_options.capture = kinelog::host::read_capture_csv(capture_path);
            if (logger_options.capture.size() < 2)
                throw kinelog::host::InputError(capture_path, 0, 0,
                                                "the capture needs at least two samples");
        }
        for (double t : presses) {
            if (!(t >= 0.0 && t < 1e6)) {
                std::fprintf(stderr, "kinelog-sim attach: --press %g: not a time in seconds\n", t);
                return 2;
            }
            logger_options.button_presses_us.push_back(static_cast<std::uint64_t>(t * 1e6));
        }
        kinelog::sim::SimUsbLogger logger(std::move(logger_options));
        if (!image.empty()) {
            if (std::filesystem::exists(image)) {
                logger.load_image(image);
            } else if (!write_back) {
                std::fprintf(stderr, "%s: no such image file\n", image.c_str());
                return 1;
            }
        }
        kinelog::sim::BusOptions options;
        options.unplug_after_in_bytes = unplug_after;
        kinelog::sim::UsbBus bus(logger, options);
        std::optional<kinelog::sim::LoggerGpioWiring> wiring;
        if (!gpiochip.empty()) wiring.emplace(logger, bus);  // its step hook before the bus runs
        bus.start();
        kinelog::sim::UmockdevBridge bridge(bus);
        if (wiring) wiring->plug_chip(bridge, gpiochip);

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
        if (wiring && !gpio_log.empty()) wiring->write_changes_csv(gpio_log);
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
