#pragma once
/// @file zmq_transport.hpp
/// Private ZeroMQ helpers of the stream sink and receiver (cppzmq stays out of public headers).
/// One message of the wire codec (a vector of parts) maps onto one ZeroMQ multipart message, part
/// for part (docs/STREAM_PROTOCOL.md §1).
#include "drumbeat/schema/wire_format.hpp"

#include <chrono>
#include <string>
#include <vector>
#include <zmq.hpp>

namespace drumbeat::recorder::detail {

/// Sends every part of `message`, handing the buffers of parts 1.. to ZeroMQ without a copy
/// (freed by ZeroMQ once sent; `message` is left empty). With `dont_wait` the call returns false
/// instead of blocking when the socket cannot take the first part (PUSH at its high-water mark,
/// or a send timeout elapsed); `message` is then left whole, for a retry. A PUB socket at its
/// high-water mark drops the message and returns true, as ZeroMQ does. Once the first part is
/// taken, the whole message is. Throws zmq::error_t on other errors (EINTR included).
bool send_message(zmq::socket_t& socket, schema::WireMessage& message, bool dont_wait);

/// Receives one multipart message if one arrives within `timeout` (negative: wait forever).
/// Returns false on timeout. Throws zmq::error_t on socket errors.
bool receive_message(zmq::socket_t& socket, std::vector<zmq::message_t>& parts,
                     std::chrono::milliseconds timeout);

/// ZMQ_LAST_ENDPOINT: the address actually bound (tcp://127.0.0.1:* becomes the chosen port).
std::string last_endpoint(zmq::socket_t& socket);

/// Clamps a duration in ms to the int ZeroMQ options take (negative stays -1: infinite).
int to_zmq_ms(std::chrono::milliseconds ms) noexcept;

} // namespace drumbeat::recorder::detail
