#include "usvt/ingest/io.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace usvt::ingest {
namespace {

std::string errno_text() {
  return std::strerror(errno);
}

bool make_address(const std::string& address, std::uint16_t port, sockaddr_in& out) {
  std::memset(&out, 0, sizeof(out));
  out.sin_family = AF_INET;
  out.sin_port = htons(port);
  return inet_pton(AF_INET, address.c_str(), &out.sin_addr) == 1;
}

// poll() for readability: 1 ready, 0 timeout, -1 error, -2 hang-up.
int wait_readable(int fd, int timeout_ms) {
  pollfd p{};
  p.fd = fd;
  p.events = POLLIN;
  while (true) {
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) return -1;
    if (ready == 0) return 0;
    if ((p.revents & POLLIN) != 0) return 1;
    if ((p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) return -2;
    return 0;
  }
}

speed_t baud_constant(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
#ifdef B460800
    case 460800:
      return B460800;
#endif
#ifdef B921600
    case 921600:
      return B921600;
#endif
    default:
      return 0;
  }
}

}  // namespace

Expected<UdpSocket> UdpSocket::bind(const std::string& address, std::uint16_t port,
                                    int receive_buffer_bytes) {
  sockaddr_in addr{};
  if (!make_address(address, port, addr)) {
    return error(StatusCode::kInvalidArgument, "not an IPv4 address: '" + address + "'");
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return error(StatusCode::kIoError, "socket(): " + errno_text());
  UdpSocket sock(fd);
  if (receive_buffer_bytes > 0) {
    // Best effort: the kernel caps it at net.core.rmem_max.
    static_cast<void>(
        ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof(receive_buffer_bytes)));
  }
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    return error(StatusCode::kIoError, "bind " + address + ":" + std::to_string(port) + ": " + errno_text());
  }
  return sock;
}

Expected<UdpSocket> UdpSocket::sender() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return error(StatusCode::kIoError, "socket(): " + errno_text());
  return UdpSocket(fd);
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}
UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

std::uint16_t UdpSocket::local_port() const {
  sockaddr_in addr{};
  socklen_t length = sizeof(addr);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &length) != 0) return 0;
  return ntohs(addr.sin_port);
}

Expected<std::size_t> UdpSocket::receive(std::uint8_t* buffer, std::size_t capacity, int timeout_ms) {
  const int ready = wait_readable(fd_, timeout_ms);
  if (ready == 0) return std::size_t{0};
  if (ready < 0) return error(StatusCode::kIoError, "poll(udp): " + errno_text());
  while (true) {
    const ssize_t got = ::recv(fd_, buffer, capacity, MSG_TRUNC);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return error(StatusCode::kIoError, "recv(udp): " + errno_text());
    return static_cast<std::size_t>(got);
  }
}

Status UdpSocket::send_to(const std::string& address, std::uint16_t port, const std::uint8_t* data,
                          std::size_t size) {
  sockaddr_in addr{};
  if (!make_address(address, port, addr)) {
    return error(StatusCode::kInvalidArgument, "not an IPv4 address: '" + address + "'");
  }
  const ssize_t sent = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  if (sent < 0 || static_cast<std::size_t>(sent) != size) {
    return error(StatusCode::kIoError,
                 "sendto " + address + ":" + std::to_string(port) + ": " + errno_text());
  }
  return Status::ok();
}

Expected<SerialPort> SerialPort::open(const std::string& device, int baud) {
  const speed_t speed = baud_constant(baud);
  if (speed == 0) return error(StatusCode::kInvalidArgument, "unsupported baud rate " + std::to_string(baud));
  const int fd = ::open(device.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return error(StatusCode::kNotFound, "open " + device + ": " + errno_text());
  SerialPort port(fd);
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0)
    return error(StatusCode::kIoError, "tcgetattr " + device + ": " + errno_text());
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    return error(StatusCode::kIoError, "termios " + device + ": " + errno_text());
  }
  return port;
}

SerialPort::SerialPort(SerialPort&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}
SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

Expected<std::size_t> SerialPort::read(std::uint8_t* buffer, std::size_t capacity, int timeout_ms) {
  const int ready = wait_readable(fd_, timeout_ms);
  if (ready == 0) return std::size_t{0};
  if (ready == -2) return error(StatusCode::kIoError, "serial device hung up");
  if (ready < 0) return error(StatusCode::kIoError, "poll(serial): " + errno_text());
  while (true) {
    const ssize_t got = ::read(fd_, buffer, capacity);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return std::size_t{0};
    if (got < 0) return error(StatusCode::kIoError, "read(serial): " + errno_text());
    if (got == 0) return error(StatusCode::kIoError, "serial device closed");
    return static_cast<std::size_t>(got);
  }
}

}  // namespace usvt::ingest
