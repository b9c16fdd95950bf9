#include "xenocan/transport.hpp"

#include <mutex>
#include <stdexcept>

namespace xenocan {

namespace {
std::map<std::string, TransportFactory>& registry() {
  static std::map<std::string, TransportFactory> r;
  return r;
}
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

// Implemented by the transport modules.
void register_udp_transport();
void register_socketcan_transport();
void register_memory_transport();

void register_builtin_transports() {
  static std::once_flag once;
  std::call_once(once, [] {
    register_udp_transport();
    register_socketcan_transport();
    register_memory_transport();
  });
}

Url parse_url(const std::string& text) {
  Url u;
  u.text = text;
  auto sep = text.find("://");
  if (sep == std::string::npos || sep == 0) {
    throw std::invalid_argument("transport URL needs a scheme, like socketcan://can0 or "
                                "udp://127.0.0.1:47000: '" + text + "'");
  }
  u.scheme = text.substr(0, sep);
  std::string rest = text.substr(sep + 3);
  std::string query;
  auto q = rest.find('?');
  if (q != std::string::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  auto colon = rest.rfind(':');
  if (colon != std::string::npos) {
    std::string port = rest.substr(colon + 1);
    u.host = rest.substr(0, colon);
    if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos ||
        port.size() > 5 || std::stoi(port) > 65535) {
      throw std::invalid_argument("bad port '" + port + "' in transport URL '" + text + "'");
    }
    u.port = std::stoi(port);
  } else {
    u.host = rest;
  }
  std::size_t pos = 0;
  while (pos < query.size()) {
    auto amp = query.find('&', pos);
    std::string item = query.substr(pos, amp == std::string::npos ? std::string::npos : amp - pos);
    pos = amp == std::string::npos ? query.size() : amp + 1;
    if (item.empty()) continue;
    auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("query item '" + item + "' of '" + text +
                                  "' is not key=value");
    }
    u.query[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return u;
}

void register_transport(const std::string& scheme, TransportFactory factory) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  registry()[scheme] = std::move(factory);
}

std::vector<std::string> transport_schemes() {
  register_builtin_transports();
  std::lock_guard<std::mutex> lock(registry_mutex());
  std::vector<std::string> out;
  for (auto& kv : registry()) out.push_back(kv.first);
  return out;
}

std::unique_ptr<Transport> open_transport(const std::string& text, bool require_open) {
  register_builtin_transports();
  Url url = parse_url(text);
  TransportFactory factory;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    auto it = registry().find(url.scheme);
    if (it == registry().end()) {
      std::string known;
      for (auto& kv : registry()) known += (known.empty() ? "" : ", ") + kv.first;
      throw std::invalid_argument("unknown transport scheme '" + url.scheme + "' in '" + text +
                                  "' (known: " + known + ")");
    }
    factory = it->second;
  }
  auto transport = factory(url);
  if (!transport->is_open() && !transport->reopen() && require_open) {
    throw std::runtime_error("cannot open " + text + ": " + transport->last_error());
  }
  return transport;
}

}  // namespace xenocan
