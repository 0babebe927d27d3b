#include "hw/tcp_stream.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

namespace bodyspace::hw {

namespace {

using Clock = std::chrono::steady_clock;

int MillisecondsLeft(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  return static_cast<int>(std::max<long long>(0, left.count()));
}

Clock::time_point Deadline(double timeout) {
  return Clock::now() + std::chrono::microseconds(static_cast<long long>(timeout * 1e6));
}

IoResult Fail(IoStatus status, std::string message) { return {status, std::move(message)}; }

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

// Waits for `events` on `fd`; kTimeout at the deadline, kError on poll failure.
IoResult PollUntil(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, MillisecondsLeft(deadline));
    if (n > 0) return {};
    if (n == 0) return Fail(IoStatus::kTimeout, "no answer in time");
    if (errno != EINTR) return Fail(IoStatus::kError, Errno("poll"));
  }
}

}  // namespace

const char* ToString(IoStatus status) {
  switch (status) {
    case IoStatus::kOk:
      return "ok";
    case IoStatus::kClosed:
      return "connection closed";
    case IoStatus::kTimeout:
      return "timeout";
    case IoStatus::kError:
      return "socket error";
  }
  return "unknown";
}

TcpStream::TcpStream(int fd) : fd_(fd) {}
TcpStream::~TcpStream() { Close(); }
TcpStream::TcpStream(TcpStream&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
TcpStream& TcpStream::operator=(TcpStream&& other) noexcept {
  if (this != &other) {
    Close();
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

void TcpStream::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

IoResult TcpStream::Connect(const std::string& host, int port, double timeout, TcpStream* stream) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
  if (rc != 0) return Fail(IoStatus::kError, "cannot resolve " + host + ": " + gai_strerror(rc));
  const auto deadline = Deadline(timeout);
  IoResult result = Fail(IoStatus::kError, "no address for " + host);
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      result = Fail(IoStatus::kError, Errno("socket"));
      continue;
    }
    TcpStream s(fd);
    if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0 && errno != EINPROGRESS) {
      result = Fail(IoStatus::kError, Errno("connect"));
      continue;
    }
    result = PollUntil(fd, POLLOUT, deadline);
    if (!result.ok()) {
      if (result.status == IoStatus::kTimeout) result.message = "connect: no answer in time";
      continue;
    }
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) {
      result = Fail(IoStatus::kError, std::string("connect: ") + std::strerror(err));
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    *stream = std::move(s);
    result = {};
    break;
  }
  ::freeaddrinfo(found);
  return result;
}

IoResult TcpStream::SendAll(const std::uint8_t* data, std::size_t size, double timeout) {
  if (fd_ < 0) return Fail(IoStatus::kClosed, "not connected");
  const auto deadline = Deadline(timeout);
  while (size > 0) {
    const ssize_t n = ::send(fd_, data, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      data += n;
      size -= static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      IoResult r = PollUntil(fd_, POLLOUT, deadline);
      if (!r.ok()) return r;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (errno == EPIPE || errno == ECONNRESET) return Fail(IoStatus::kClosed, Errno("send"));
    return Fail(IoStatus::kError, Errno("send"));
  }
  return {};
}

IoResult TcpStream::ReceiveExact(std::uint8_t* data, std::size_t size, double timeout) {
  if (fd_ < 0) return Fail(IoStatus::kClosed, "not connected");
  const auto deadline = Deadline(timeout);
  while (size > 0) {
    const ssize_t n = ::recv(fd_, data, size, MSG_DONTWAIT);
    if (n > 0) {
      data += n;
      size -= static_cast<std::size_t>(n);
      continue;
    }
    if (n == 0) return Fail(IoStatus::kClosed, "the peer closed the connection");
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      IoResult r = PollUntil(fd_, POLLIN, deadline);
      if (!r.ok()) return r;
      continue;
    }
    if (errno == EINTR) continue;
    if (errno == ECONNRESET) return Fail(IoStatus::kClosed, Errno("recv"));
    return Fail(IoStatus::kError, Errno("recv"));
  }
  return {};
}

bool TcpStream::WaitReadable(double timeout) const {
  if (fd_ < 0) return false;
  return PollUntil(fd_, POLLIN, Deadline(timeout)).ok();
}

TcpListener::~TcpListener() { Close(); }

void TcpListener::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

IoResult TcpListener::Listen(int port) {
  Close();
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return Fail(IoStatus::kError, Errno("socket"));
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    IoResult r = Fail(IoStatus::kError, Errno("bind"));
    Close();
    return r;
  }
  if (::listen(fd_, 4) != 0) {
    IoResult r = Fail(IoStatus::kError, Errno("listen"));
    Close();
    return r;
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  return {};
}

IoResult TcpListener::Accept(double timeout, TcpStream* stream) {
  if (fd_ < 0) return Fail(IoStatus::kClosed, "not listening");
  IoResult r = PollUntil(fd_, POLLIN, Deadline(timeout));
  if (!r.ok()) return r;
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0) return Fail(IoStatus::kError, Errno("accept"));
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  *stream = TcpStream(fd);
  return {};
}

}  // namespace bodyspace::hw
