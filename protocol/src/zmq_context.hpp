#pragma once
// The one ZeroMQ context of a process (endpoint.cpp), shared by the endpoints and the CURVE handler.

#include <zmq.hpp>

namespace capsim::protocol::detail {

/// Deliberately never destroyed: zmq_ctx_term() blocks while any socket is open, and a process that exits
/// from an error path must never hang on it.
zmq::context_t& process_context();

} // namespace capsim::protocol::detail
