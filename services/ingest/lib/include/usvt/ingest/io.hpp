#pragma once
// Small POSIX transports for live sensors: a UDP socket (receive on a port, send to host:port) and a serial
// port (termios, raw 8N1). Move-only owners of their file descriptor.

#include <cstddef>
#include <cstdint>
#include <string>

#include "usvt/common/status.hpp"

namespace usvt::ingest {

class UdpSocket {
 public:
  // Binds to `address`:`port` for receiving (port 0: an ephemeral port, see local_port()).
  // `receive_buffer_bytes` > 0 asks the kernel for that SO_RCVBUF. kIoError names the address and the errno
  // text.
  [[nodiscard]] static Expected<UdpSocket> bind(const std::string& address, std::uint16_t port,
                                                int receive_buffer_bytes = 0);
  // An unbound socket for sending.
  [[nodiscard]] static Expected<UdpSocket> sender();

  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  [[nodiscard]] std::uint16_t local_port() const;
  // Waits up to `timeout_ms` (-1: forever) for one datagram. Returns its size (0 on timeout; a datagram
  // larger than `capacity` is truncated by the kernel and reported with its full size > capacity). kIoError
  // on failure.
  [[nodiscard]] Expected<std::size_t> receive(std::uint8_t* buffer, std::size_t capacity, int timeout_ms);
  [[nodiscard]] Status send_to(const std::string& address, std::uint16_t port, const std::uint8_t* data,
                               std::size_t size);
  [[nodiscard]] int fd() const { return fd_; }

 private:
  explicit UdpSocket(int fd) : fd_(fd) {}
  int fd_ = -1;
};

class SerialPort {
 public:
  // Opens `device` (e.g. /dev/ttyUSB0) raw 8N1 at `baud` (1200 ... 921600). kNotFound if the device cannot be
  // opened, kInvalidArgument for an unsupported baud rate, kIoError if termios fails.
  [[nodiscard]] static Expected<SerialPort> open(const std::string& device, int baud);

  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  // Waits up to `timeout_ms` for bytes; 0 on timeout. kIoError when the device went away (read error or
  // hang-up).
  [[nodiscard]] Expected<std::size_t> read(std::uint8_t* buffer, std::size_t capacity, int timeout_ms);

 private:
  explicit SerialPort(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace usvt::ingest
