#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace bodyspace::hw {

// What a socket operation came to. Deadlines are explicit because a robot controller that
// stops answering must end a run, not hang it.
enum class IoStatus { kOk, kClosed, kTimeout, kError };
const char* ToString(IoStatus status);

struct IoResult {
  IoStatus status = IoStatus::kOk;
  std::string message;  // empty when kOk
  bool ok() const { return status == IoStatus::kOk; }
};

// A connected TCP socket (POSIX), owned: moving transfers it, destruction closes it. Nagle is
// off since every message is small and waits for an answer.
class TcpStream {
 public:
  TcpStream() = default;
  explicit TcpStream(int fd);  // takes ownership of a connected socket
  ~TcpStream();
  TcpStream(TcpStream&& other) noexcept;
  TcpStream& operator=(TcpStream&& other) noexcept;
  TcpStream(const TcpStream&) = delete;
  TcpStream& operator=(const TcpStream&) = delete;

  // Resolves `host` (name or dotted address) and connects within `timeout` s.
  static IoResult Connect(const std::string& host, int port, double timeout, TcpStream* stream);

  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  void Close();

  // Sends all `size` bytes or fails; never raises SIGPIPE.
  IoResult SendAll(const std::uint8_t* data, std::size_t size, double timeout);
  // Receives exactly `size` bytes within `timeout` s (from the call); kClosed on end of stream.
  IoResult ReceiveExact(std::uint8_t* data, std::size_t size, double timeout);
  // Whether bytes (or the end of the stream) are ready within `timeout` s.
  bool WaitReadable(double timeout) const;

 private:
  int fd_ = -1;
};

// A listening socket on 127.0.0.1 (tests and fake controllers only ever listen on loopback).
class TcpListener {
 public:
  TcpListener() = default;
  ~TcpListener();
  TcpListener(const TcpListener&) = delete;
  TcpListener& operator=(const TcpListener&) = delete;

  // Binds 127.0.0.1:`port` (0: an ephemeral port, see port()).
  IoResult Listen(int port = 0);
  int port() const { return port_; }
  int fd() const { return fd_; }
  IoResult Accept(double timeout, TcpStream* stream);
  void Close();

 private:
  int fd_ = -1;
  int port_ = 0;
};

}  // namespace bodyspace::hw
