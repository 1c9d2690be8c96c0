#pragma once
// Typed YAML configuration. A ConfigReader hands out values by key and records every problem (missing
// required key, unknown key, wrong type) with the key's full path and line; finish() turns them into one
// Status.
//
//   auto reader = ConfigReader::from_file("deploy/config/track.yaml");
//   if (!reader) return reader.status();
//   TrackConfig c;
//   c.high_thresh = reader->required<double>("tracker.high_thresh");
//   c.frame_rate_hz = reader->optional<double>("tracker.frame_rate_hz", 30.0);
//   USVT_RETURN_IF_ERROR(reader->finish());   // also rejects keys nobody asked for
//   logger.info("effective configuration:\n{}", reader->effective_yaml());

#include <memory>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"

namespace usvt::config {

class ConfigReader {
 public:
  static Expected<ConfigReader> from_file(const std::string& path);
  // `source` names the text in messages (e.g. "<command line>").
  static Expected<ConfigReader> from_string(const std::string& yaml_text,
                                            const std::string& source = "<string>");

  ConfigReader(ConfigReader&&) noexcept;
  ConfigReader& operator=(ConfigReader&&) noexcept;
  ~ConfigReader();

  // Keys are dotted paths ("cluster.dbscan.eps_m"). On a problem the error is recorded and T{} / the default
  // is returned, so loading continues and every problem is reported at once by finish().
  template <typename T>
  T required(const std::string& key);
  template <typename T>
  T optional(const std::string& key, const T& fallback);
  [[nodiscard]] bool has(const std::string& key) const;

  // Records a domain error for a key that parsed but is not acceptable (e.g. "eps_m must be > 0").
  void reject(const std::string& key, const std::string& why);

  // Marks a whole subtree as consumed by another loader (so it is not reported as unknown).
  void accept_subtree(const std::string& key);

  // Ok, or kInvalidArgument listing every problem: "file.yaml: missing required key 'a.b'; ...".
  [[nodiscard]] Status finish();

  // Every problem recorded so far, in order ("file.yaml:3: key 'a.b' must be a number, got 'x'"); finish()
  // adds the unknown keys.
  [[nodiscard]] const std::vector<std::string>& problems() const;

  // The values that were read (defaults included), as YAML, for logging the effective configuration once.
  [[nodiscard]] std::string effective_yaml() const;
  [[nodiscard]] const std::string& source() const;

 private:
  struct Impl;
  explicit ConfigReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// One section of a configuration file, e.g. the "cluster" of cluster.yaml: keys are named relative to the
// prefix ("dbscan.eps" is cluster.dbscan.eps; prefix "" reads top-level keys) and read and checked through
// the reader, so every problem (missing required key, wrong type, rejected value) is recorded there with its
// file:line, and reader.finish() lists them all together with the unknown keys, the section's included. A
// stage's loader reads its section with one of these and returns first_error() or status().
//
//   Section in(reader, "cluster");
//   c.eps = in.required<double>("dbscan.eps");
//   in.require(c.eps > 0.0, "dbscan.eps", "must be > 0");   // "cluster.yaml:3: key 'cluster.dbscan.eps' ..."
//   if (!in.ok()) return in.first_error();
class Section {
 public:
  Section(ConfigReader& reader, std::string prefix);

  [[nodiscard]] std::string key(const std::string& name) const;
  [[nodiscard]] bool has(const std::string& name) const { return reader_.has(key(name)); }
  template <typename T>
  T required(const std::string& name) {
    return reader_.required<T>(key(name));
  }
  template <typename T>
  T optional(const std::string& name, const T& fallback) {
    return reader_.optional<T>(key(name), fallback);
  }
  void reject(const std::string& name, const std::string& why) { reader_.reject(key(name), why); }
  // reject(name, why) unless ok.
  void require(bool ok, const std::string& name, const std::string& why) {
    if (!ok) reject(name, why);
  }

  // Whether no problem was recorded in the reader since this section was opened.
  [[nodiscard]] bool ok() const;
  // Ok, or kInvalidArgument with the first problem recorded since this section was opened.
  [[nodiscard]] Status first_error() const;
  // Ok, or kInvalidArgument listing every problem recorded since this section was opened, first first.
  [[nodiscard]] Status status() const;
  [[nodiscard]] const std::string& source() const { return reader_.source(); }

 private:
  ConfigReader& reader_;
  std::string prefix_;
  std::size_t first_problem_;  // problems the reader had before this section was opened
};

// Explicitly instantiated for: bool, int, unsigned, long, unsigned long, long long, unsigned long long,
// double, float, std::string, std::vector<double>, std::vector<int>, std::vector<std::string>.

}  // namespace usvt::config
