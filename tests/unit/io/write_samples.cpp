// Writes sample capsim files into the folder given as the only argument, for check_h5py.py:
//   diagnostics.h5 + diagnostics.csv   closed cleanly, 50 rows, attributes G and law
//   killed.h5                          the same columns; its writer flushed 30 rows, then was SIGKILL-ed
//   exchange.h5                        a recording: set-up arrays and 4 steps of 5 x 3 positions

#include "capsim/io/hdf5.hpp"
#include "capsim/io/time_series.hpp"

#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

const std::vector<std::string> columns{"step", "kt", "D", "theta"};

std::array<double, 4> row_of(int step) {
    return {static_cast<double>(step), 0.01 * step / 3.0, 0.1 * std::sin(step), std::atan(1.0) - 1e-3 * step};
}

void write_closed(const std::string& folder) {
    capsim::io::Hdf5TimeSeries h5(folder + "/diagnostics.h5", columns);
    capsim::io::CsvTimeSeries csv(folder + "/diagnostics.csv", columns);
    h5.set_attribute("G", 0.05);
    h5.set_attribute("law", std::string("neo-hookean"));
    for (int step = 0; step < 50; ++step) {
        h5.append(row_of(step));
        csv.append(row_of(step));
    }
    h5.close();
    csv.close();
}

void write_killed(const std::string& folder) {
    const pid_t child = ::fork();
    if (child == 0) {
        capsim::io::Hdf5TimeSeries h5(folder + "/killed.h5", columns);
        for (int step = 0; step < 40; ++step) {
            h5.append(row_of(step));
            if (step % 10 == 9 && step < 30) {
                h5.flush();
            }
        }
        ::kill(::getpid(), SIGKILL);
        ::_exit(1);
    }
    int status = 0;
    if (child < 0 || ::waitpid(child, &status, 0) != child || !WIFSIGNALED(status)) {
        throw std::runtime_error("the killed writer did not die by a signal");
    }
}

void write_recording(const std::string& folder) {
    capsim::io::Hdf5Recorder recorder(folder + "/exchange.h5");
    std::vector<double> nodes(15);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        nodes[i] = 0.5 * static_cast<double>(i);
    }
    const std::array<std::size_t, 2> shape{5, 3};
    recorder.write_array("setup/membrane/nodes", shape, std::span<const double>(nodes));
    recorder.set_attribute("setup/membrane", "law", std::string("skalak"));
    recorder.create_extendable("steps/index", {});
    recorder.create_extendable("steps/positions", {5, 3});
    for (int step = 0; step < 4; ++step) {
        const std::array<double, 1> index{static_cast<double>(step)};
        recorder.append("steps/index", index);
        for (auto& x : nodes) {
            x += 1.0;
        }
        recorder.append("steps/positions", nodes);
    }
    recorder.close();
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s FOLDER\n", argv[0]);
        return 2;
    }
    try {
        write_closed(argv[1]);
        write_killed(argv[1]);
        write_recording(argv[1]);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "io_write_samples: %s\n", e.what());
        return 1;
    }
    return 0;
}
