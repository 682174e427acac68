#include "capsim/protocol/control_messages.hpp"

#include "message_fields.hpp"

#include "capsim/core/error.hpp"

namespace capsim::protocol {

Message ControlRequest::write() const {
    Message m(type, step, static_cast<double>(step));
    m.set(std::string(control_key::path), path);
    if (case_fingerprint) {
        m.set(std::string(control_key::case_fingerprint), *case_fingerprint);
    }
    return m;
}

ControlRequest ControlRequest::read(const Message& m) {
    const MessageType t = m.type();
    CAPSIM_VERIFY(t == MessageType::output || t == MessageType::checkpoint || t == MessageType::restore,
                  m.describe() << " is not a control request (output, checkpoint or restore)");
    ControlRequest request{t, m.step(), m.text(control_key::path), std::nullopt};
    if (m.has(control_key::case_fingerprint)) {
        request.case_fingerprint = m.text(control_key::case_fingerprint);
    }
    return request;
}

void OutputAck::write(Message& ack) const {
    ack.set(std::string(control_key::files),
            detail::join_list(std::vector<std::string>(files.begin(), files.end())));
}

OutputAck OutputAck::read(const Message& ack, const std::filesystem::path& requested) {
    OutputAck out;
    if (ack.has(control_key::files)) {
        for (const std::string& item : detail::split_list(ack.text(control_key::files))) {
            out.files.emplace_back(item);
        }
    }
    if (out.files.empty()) {
        out.files.push_back(requested);
    }
    return out;
}

} // namespace capsim::protocol
