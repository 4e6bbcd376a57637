#include "callback_sender.h"

#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cctype>
#include <cstdio>
#include <utility>

// httplib last: it pulls in <resolv.h>, whose macros break other headers.
#include <httplib.h>

namespace unfold::server {
namespace {

constexpr std::size_t kMaxUrlLength = 2048;

struct UrlParts {
  std::string origin;  //!< scheme://host[:port]
  std::string path;    //!< "/..." (with the query), "/" when absent
};

UrlParts split_url(std::string_view url) {
  const auto scheme_end = url.find("://");
  const auto path_start = url.find_first_of("/?#", scheme_end + 3);
  UrlParts parts;
  parts.origin = std::string(url.substr(0, path_start));
  parts.path = path_start == std::string_view::npos ? "/" : std::string(url.substr(path_start));
  if (parts.path.front() != '/') parts.path = "/" + parts.path;
  if (const auto hash = parts.path.find('#'); hash != std::string::npos) parts.path.resize(hash);
  return parts;
}

Status bad_url(const std::string& why) {
  return fail(Errc::invalid_argument, "callback_url: " + why, "/callback_url");
}

//! The authority (host[:port]) must be a non-empty host and, when present, a port in 1..65535.
Status check_authority(std::string_view authority) {
  if (authority.empty()) return bad_url("the URL has no host");
  if (authority.find('@') != std::string_view::npos) return bad_url("credentials in the URL are not allowed");
  std::string_view host = authority;
  if (host.front() == '[') {  // an IPv6 literal
    const auto close = host.find(']');
    if (close == std::string_view::npos) return bad_url("unterminated IPv6 address");
    host = host.substr(close + 1);
    if (host.empty()) return {};
    if (host.front() != ':') return bad_url("junk after the IPv6 address");
  } else if (const auto colon = host.find(':'); colon == 0) {
    return bad_url("the URL has no host");
  }
  const auto colon = host.rfind(':');
  if (colon == std::string_view::npos) return {};
  const std::string_view port = host.substr(colon + 1);
  if (port.empty() || port.size() > 5) return bad_url("the port must be 1..65535");
  int value = 0;
  for (const char c : port) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return bad_url("the port must be numeric");
    value = value * 10 + (c - '0');
  }
  if (value < 1 || value > 65535) return bad_url("the port must be 1..65535");
  return {};
}

}  // namespace

Status check_callback_url(std::string_view url) {
  if (url.size() > kMaxUrlLength) return bad_url("longer than 2048 characters");
  for (const char c : url)
    if (c <= ' ' || c >= 127) return bad_url("only printable ASCII without spaces is allowed");
  std::string lower(url.substr(0, 8));
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::size_t scheme = 0;
  if (lower.starts_with("http://"))
    scheme = 7;
  else if (lower.starts_with("https://"))
    scheme = 8;
  else
    return bad_url("only http:// and https:// URLs are allowed");
  const std::string_view rest = url.substr(scheme);
  return check_authority(rest.substr(0, rest.find_first_of("/?#")));
}

std::string callback_signature(std::string_view secret, std::string_view body) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  HMAC(EVP_sha256(), secret.data(), static_cast<int>(secret.size()),
       reinterpret_cast<const unsigned char*>(body.data()), body.size(), digest, &length);
  std::string out = "sha256=";
  char hex[3];
  for (unsigned int i = 0; i < length; ++i) {
    std::snprintf(hex, sizeof hex, "%02x", digest[i]);
    out += hex;
  }
  return out;
}

CallbackSender::CallbackSender(CallbackOptions options) : options_(std::move(options)) {
  thread_ = std::thread([this] { loop(); });
}

CallbackSender::~CallbackSender() { stop(); }

void CallbackSender::send(std::string url, std::string job_id, std::string body) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    if (pending_.size() >= options_.max_pending) {
      ++abandoned_;
      std::fprintf(stderr, "{\"level\":\"warn\",\"message\":\"callback for job %s dropped: %zu pending\"}\n",
                   job_id.c_str(), pending_.size());
      return;
    }
    pending_.push_back(Delivery{std::move(url), std::move(job_id), std::move(body)});
  }
  wake_.notify_one();
}

void CallbackSender::stop(std::chrono::milliseconds grace) {
  {
    std::unique_lock lock(mutex_);
    idle_.wait_for(lock, grace, [this] { return pending_.empty() && !busy_; });
    stopping_ = true;
    pending_.clear();
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

int CallbackSender::delivered() const {
  std::lock_guard lock(mutex_);
  return delivered_;
}

int CallbackSender::abandoned() const {
  std::lock_guard lock(mutex_);
  return abandoned_;
}

bool CallbackSender::pause(std::chrono::milliseconds delay) {
  std::unique_lock lock(mutex_);
  return !wake_.wait_for(lock, delay, [this] { return stopping_; });
}

void CallbackSender::loop() {
  for (;;) {
    Delivery delivery;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !pending_.empty(); });
      if (stopping_) return;
      delivery = std::move(pending_.front());
      pending_.pop_front();
      busy_ = true;
    }
    bool ok = false;
    auto backoff = options_.first_backoff;
    for (int i = 0; i < options_.attempts && !ok; ++i) {
      if (i > 0 && !pause(backoff)) break;
      if (i > 0) backoff *= 2;
      ok = attempt(delivery);
    }
    std::lock_guard lock(mutex_);
    busy_ = false;
    idle_.notify_all();
    ++(ok ? delivered_ : abandoned_);
    if (!ok)
      std::fprintf(stderr,
                   "{\"level\":\"warn\",\"message\":\"callback for job %s abandoned after %d attempts\"}\n",
                   delivery.job_id.c_str(), options_.attempts);
  }
}

//! One POST; true on a 2xx answer. Exceptions (httplib's, bad_alloc) count as a failed attempt.
bool CallbackSender::attempt(const Delivery& delivery) const {
  try {
    const UrlParts parts = split_url(delivery.url);
    httplib::Client client(parts.origin);
    const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(options_.timeout);
    const auto micros = std::chrono::duration_cast<std::chrono::microseconds>(options_.timeout - seconds);
    client.set_connection_timeout(seconds.count(), micros.count());
    client.set_read_timeout(seconds.count(), micros.count());
    client.set_write_timeout(seconds.count(), micros.count());
    httplib::Headers headers = {{"User-Agent", "unfold-server"}, {"X-Unfold-Job-Id", delivery.job_id}};
    if (!options_.secret.empty())
      headers.emplace("X-Unfold-Signature", callback_signature(options_.secret, delivery.body));
    const auto res = client.Post(parts.path.c_str(), headers, delivery.body, "application/json");
    return res && res->status >= 200 && res->status < 300;
  } catch (...) {
    return false;
  }
}

}  // namespace unfold::server
