#include "capsim/protocol/curve.hpp"

#include "zmq_context.hpp"

#include "capsim/core/error.hpp"

#include <zmq.hpp>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace capsim::protocol {

CurveKeyPair make_curve_key_pair() {
    CAPSIM_VERIFY(zmq_has("curve") != 0, "this libzmq has no CURVE security: tcp needs it (install a libzmq "
                                         "built with libsodium, or set transport.curve = false)");
    char public_key[41] = {};
    char secret_key[41] = {};
    CAPSIM_VERIFY(zmq_curve_keypair(public_key, secret_key) == 0,
                  "cannot make a CURVE key pair: " << zmq_strerror(zmq_errno()));
    return {public_key, secret_key};
}

void write_curve_key_file(const std::string& path, const CurveKeyPair& participant,
                          const std::string& server_public_key) {
    const std::string text = "server_public=" + server_public_key + "\npublic=" + participant.public_key +
                             "\nsecret=" + participant.secret_key + "\n";
    // Created 0600 from the start: the secret is never readable by anyone else, not even for a moment.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    const int error = errno;
    CAPSIM_VERIFY(fd >= 0, "cannot write the key file '" << path << "': " << std::strerror(error));
    const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    const bool closed = ::close(fd) == 0;
    CAPSIM_VERIFY(written && closed, "cannot write the key file '" << path << "'");
}

CurveSettings read_curve_key_file(const std::string& path) {
    std::ifstream in(path);
    CAPSIM_VERIFY(in.good(), "cannot read the CURVE key file '" << path << "'");
    std::map<std::string, std::string> values;
    for (std::string line; std::getline(in, line);) {
        const auto equals = line.find('=');
        CAPSIM_VERIFY(equals != std::string::npos, "the CURVE key file '" << path << "' has the line '"
                                                                          << line << "'; expected key=value");
        values[line.substr(0, equals)] = line.substr(equals + 1);
    }
    CurveSettings settings;
    for (const auto& [key, into] : {std::pair{"server_public", &settings.peer_public_key},
                                    {"public", &settings.own.public_key},
                                    {"secret", &settings.own.secret_key}}) {
        const auto it = values.find(key);
        CAPSIM_VERIFY(it != values.end() && it->second.size() == 40, "the CURVE key file '"
                                                                         << path << "' needs '" << key
                                                                         << "=' with a 40-character Z85 key");
        *into = it->second;
    }
    return settings;
}

namespace detail {

namespace {

struct ZapState {
    std::mutex mutex;
    std::map<std::string, std::string> allowed;              // domain -> the client public key (Z85)
    std::map<std::string, std::vector<std::string>> refused; // domain -> refused connections
    bool started = false;
};

ZapState& zap_state() {
    static auto* state = new ZapState; // never destroyed: the handler thread may outlive main()
    return *state;
}

std::string z85(const zmq::message_t& key) {
    if (key.size() != 32) {
        return "(a key of " + std::to_string(key.size()) + " bytes)";
    }
    char text[41] = {};
    zmq_z85_encode(text, static_cast<const std::uint8_t*>(key.data()), 32);
    return text;
}

/// RFC 27: each request is version, request id, domain, address, identity, mechanism, credentials...;
/// the reply is version, request id, status code, status text, user id, metadata.
void serve_zap(std::promise<void>* bound) {
    zmq::socket_t socket(process_context(), zmq::socket_type::rep);
    socket.set(zmq::sockopt::linger, 0);
    socket.bind("inproc://zeromq.zap.01");
    bound->set_value();
    while (true) {
        std::vector<zmq::message_t> request;
        do {
            zmq::message_t part;
            if (!socket.recv(part)) {
                break;
            }
            request.push_back(std::move(part));
        } while (request.back().more());
        if (request.size() < 6) {
            continue;
        }
        const std::string domain = request[2].to_string();
        const std::string address = request[3].to_string();
        const std::string mechanism = request[5].to_string();
        const std::string key = mechanism == "CURVE" && request.size() >= 7 ? z85(request[6]) : "(none)";
        bool ok = false;
        {
            ZapState& state = zap_state();
            std::lock_guard lock(state.mutex);
            const auto it = state.allowed.find(domain);
            ok = it != state.allowed.end() && mechanism == "CURVE" && it->second == key;
            if (!ok) {
                state.refused[domain].push_back("a process at " + address + " offered the " + mechanism +
                                                " key " + key);
            }
        }
        const std::string code = ok ? "200" : "400";
        const std::string text = ok ? "OK" : "not the key of this endpoint's participant";
        socket.send(zmq::buffer(std::string("1.0")), zmq::send_flags::sndmore);
        socket.send(request[1], zmq::send_flags::sndmore);
        socket.send(zmq::buffer(code), zmq::send_flags::sndmore);
        socket.send(zmq::buffer(text), zmq::send_flags::sndmore);
        socket.send(zmq::buffer(std::string()), zmq::send_flags::sndmore);
        socket.send(zmq::buffer(std::string()), zmq::send_flags::none);
    }
}

} // namespace

void allow_curve_client(const std::string& domain, const std::string& client_public_key) {
    ZapState& state = zap_state();
    std::lock_guard lock(state.mutex);
    state.allowed[domain] = client_public_key;
    state.refused.erase(domain);
    if (!state.started) {
        state.started = true;
        // libzmq asks the handler only if it is bound when a connection arrives: wait for the bind.
        std::promise<void> bound;
        std::future<void> ready = bound.get_future();
        std::thread(serve_zap, &bound).detach(); // answers for the life of the process
        ready.wait();
    }
}

void forget_curve_domain(const std::string& domain) {
    ZapState& state = zap_state();
    std::lock_guard lock(state.mutex);
    state.allowed.erase(domain);
    state.refused.erase(domain);
}

std::vector<std::string> take_refused_curve_clients(const std::string& domain) {
    ZapState& state = zap_state();
    std::lock_guard lock(state.mutex);
    std::vector<std::string> out;
    if (const auto it = state.refused.find(domain); it != state.refused.end()) {
        out.swap(it->second);
    }
    return out;
}

} // namespace detail

} // namespace capsim::protocol
