#include "transport/participant.h"

#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include "transport/stall_watch.h"

namespace maglev::transport {

namespace dds = eprosima::fastdds::dds;

namespace {

// Profiles are process-wide in Fast DDS: load each file once, however many
// participants a process (or a test) creates.
void load_profiles_once(const std::vector<std::string>& files) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  for (const auto& file : files) {
    if (loaded.contains(file)) continue;
    if (!std::filesystem::exists(file)) {
      throw std::runtime_error("DDS profile file not found: " + file);
    }
    if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("DDS profile file could not be loaded (invalid XML?): " + file);
    }
    loaded.insert(file);
  }
}

// Intraprocess delivery runs a reader's listener on the writing thread. When that thread is a
// writer's flow-controller thread (a synchronous writer falls back to it whenever a send does
// not complete at once), it holds the flow controller's std::mutex, and a listener that writes
// to a writer of the same participant whose older sample is still queued there locks that mutex
// again: a self-deadlock (FlowControllerImpl::run / remove_change_impl, Fast DDS 2.9.1). Our
// listeners write (the supervisor answers recorder/status with supervisor/state), and two
// participants share a process in the tests and in in-process tools, so every process turns it
// off before its first participant: local peers then meet through the transports and their
// listeners run on receive threads, as between processes. Set here rather than in qos.xml so
// that custom profile files cannot bring it back.
void disable_intraprocess_delivery_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    namespace xml = eprosima::fastrtps::xmlparser;
    auto settings = xml::XMLProfileManager::library_settings();
    settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    xml::XMLProfileManager::library_settings(settings);
  });
}

const char* participant_status(
    eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS s) {
  using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
  switch (s) {
    case S::DISCOVERED_PARTICIPANT:
      return "DISCOVERED";
    case S::CHANGED_QOS_PARTICIPANT:
      return "CHANGED";
    case S::REMOVED_PARTICIPANT:
      return "REMOVED";
    case S::DROPPED_PARTICIPANT:
      return "DROPPED";
  }
  return "?";
}

const char* writer_status(eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS s) {
  using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
  switch (s) {
    case S::DISCOVERED_WRITER:
      return "DISCOVERED";
    case S::CHANGED_QOS_WRITER:
      return "CHANGED";
    case S::REMOVED_WRITER:
      return "REMOVED";
  }
  return "?";
}

const char* reader_status(eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS s) {
  using S = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
  switch (s) {
    case S::DISCOVERED_READER:
      return "DISCOVERED";
    case S::CHANGED_QOS_READER:
      return "CHANGED";
    case S::REMOVED_READER:
      return "REMOVED";
  }
  return "?";
}

std::string profiles_dir() {
  if (const char* dir = std::getenv("MAGLEV_PROFILES_DIR"); dir && *dir) return dir;
  // Installed (cmake --install, the .deb), a program in <prefix>/bin finds the profiles in
  // <prefix>/share/maglev_hil (cmake/install.cmake): the source tree may be on another machine,
  // or be a newer one. A program in the build tree has no such directory and reads the source's.
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    const std::filesystem::path installed =
        exe.parent_path().parent_path() / "share" / "maglev_hil" / "profiles";
    if (std::filesystem::is_directory(installed, error)) return installed.string();
  }
  return std::string(MAGLEV_SOURCE_DIR) + "/deploy/profiles";
}

}  // namespace

/// Keeps the participant's last discovery events as text. Fast DDS calls it on its discovery
/// threads (never on a loop thread), so a mutex is enough; the status mask is empty, so it takes
/// no data or matching callbacks away from the readers' and writers' own listeners.
class DiscoveryHistory : public dds::DomainParticipantListener {
 public:
  std::vector<std::string> lines() const {
    std::lock_guard lock(mutex_);
    return {lines_.begin(), lines_.end()};
  }

  void on_participant_discovery(
      dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    std::ostringstream line;
    line << "participant " << participant_status(info.status) << " '"
         << info.info.m_participantName.to_string() << "' " << info.info.m_guid.guidPrefix;
    add(line.str());
    PeerOrigin origin{};
    std::copy(std::begin(info.info.m_guid.guidPrefix.value),
              std::end(info.info.m_guid.guidPrefix.value), origin.begin());
    const bool lost =
        info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT;
    {
      std::lock_guard lock(mutex_);
      if (!lost) {
        names_[origin] = info.info.m_participantName.to_string();
        // With Security, the subject of the certificate it authenticated with (PKI-DH's identity
        // token carries it as dds.cert.sn).
        for (const auto& property : info.info.identity_token_.properties()) {
          if (property.name() == "dds.cert.sn") subjects_[origin] = property.value();
        }
      }
    }
    if (lost) {
      std::lock_guard lock(watchers_mutex_);  // held while calling: unwatch() waits for a call
      for (const auto& [handle, watcher] : watchers_) watcher(origin);
    }
  }

  std::string name_of(const PeerOrigin& origin) const {
    std::lock_guard lock(mutex_);
    const auto it = names_.find(origin);
    return it == names_.end() ? std::string() : it->second;
  }
  std::string subject_of(const PeerOrigin& origin) const {
    std::lock_guard lock(mutex_);
    const auto it = subjects_.find(origin);
    return it == subjects_.end() ? std::string() : it->second;
  }
  int watch(Participant::PeerLost on_lost) {
    std::lock_guard lock(watchers_mutex_);
    watchers_.emplace(++last_handle_, std::move(on_lost));
    return last_handle_;
  }
  void unwatch(int handle) {
    std::lock_guard lock(watchers_mutex_);
    watchers_.erase(handle);
  }
  void on_publisher_discovery(dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::ostringstream line;
    line << "writer " << writer_status(info.status) << " " << info.info.topicName().to_string()
         << " " << info.info.guid();
    add(line.str());
    using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    std::lock_guard lock(writers_mutex_);  // held while calling: unwatch_writers() waits for it
    if (info.status == S::REMOVED_WRITER) {
      writers_.erase(info.info.guid());
      return;
    }
    WriterSeen seen;
    seen.topic = info.info.topicName().to_string();
    seen.partitions = info.info.m_qos.m_partition.names();
    const auto& prefix = info.info.guid().guidPrefix.value;
    std::copy(std::begin(prefix), std::end(prefix), seen.origin.begin());
    for (const auto& [handle, watcher] : writer_watchers_) watcher(seen);
    writers_[info.info.guid()] = std::move(seen);
  }
  int watch_writers(Participant::WriterDiscovered on_writer) {
    std::lock_guard lock(writers_mutex_);
    for (const auto& [guid, seen] : writers_) on_writer(seen);
    writer_watchers_.emplace(++last_handle_writers_, std::move(on_writer));
    return last_handle_writers_;
  }
  void unwatch_writers(int handle) {
    std::lock_guard lock(writers_mutex_);
    writer_watchers_.erase(handle);
  }
  void on_subscriber_discovery(dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    std::ostringstream line;
    line << "reader " << reader_status(info.status) << " " << info.info.topicName().to_string()
         << " " << info.info.guid();
    add(line.str());
  }

  /// A line of this process's own, e.g. a stall and what was re-announced after it.
  void note(std::string what) { add(std::move(what)); }

 private:
  void add(std::string what) {
    const double t_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.3f s ", t_s);
    std::lock_guard lock(mutex_);
    if (lines_.size() == kKeep) lines_.pop_front();
    lines_.push_back(stamp + what);
  }

  static constexpr std::size_t kKeep = 512;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  mutable std::mutex mutex_;
  std::deque<std::string> lines_;
  std::map<PeerOrigin, std::string> names_;     // under mutex_: every participant ever seen
  std::map<PeerOrigin, std::string> subjects_;  // under mutex_: their certificates' subjects
  std::mutex watchers_mutex_;
  std::map<int, Participant::PeerLost> watchers_;
  int last_handle_ = 0;
  std::mutex writers_mutex_;
  /// The remote writers known now (removed ones erased), replayed to a new watcher.
  std::map<eprosima::fastrtps::rtps::GUID_t, WriterSeen> writers_;
  std::map<int, Participant::WriterDiscovered> writer_watchers_;
  int last_handle_writers_ = 0;
};

namespace {

/// The Fast DDS built-in security plugins for identity "DIR/NAME" (make-lab-pki.sh's layout).
void enable_security(dds::DomainParticipantQos& qos, const std::string& identity) {
  namespace fs = std::filesystem;
  const fs::path id = fs::absolute(identity);
  const fs::path dir = id.parent_path();
  const std::string name = id.filename().string();
  const fs::path ca = dir / "ca.pem", cert = dir / (name + ".pem"), key = dir / (name + ".key"),
                 governance = dir / "governance.p7s",
                 permissions = dir / ("permissions_" + name + ".p7s");
  for (const fs::path& f : {ca, cert, key, governance, permissions}) {
    if (!fs::exists(f)) {
      throw std::runtime_error("DDS Security identity " + identity + ": " + f.string() +
                               " is missing (deploy/security/make-lab-pki.sh makes it)");
    }
  }
  auto& p = qos.properties().properties();
  auto file = [](const fs::path& f) { return "file://" + f.string(); };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(cert));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

std::vector<std::string> Participant::default_profile_files() {
  if (const char* env = std::getenv("MAGLEV_DDS_PROFILES"); env && *env) {
    std::vector<std::string> files;
    std::string all(env);
    std::size_t start = 0;
    while (start <= all.size()) {
      std::size_t end = all.find(':', start);
      if (end == std::string::npos) end = all.size();
      if (end > start) files.push_back(all.substr(start, end - start));
      start = end + 1;
    }
    return files;
  }
  return {profiles_dir() + "/qos.xml", profiles_dir() + "/local.xml"};
}

Participant::Participant(const ParticipantConfig& config) : rig_(config.rig), name_(config.name) {
  load_profiles_once(config.profile_files.empty() ? default_profile_files() : config.profile_files);
  disable_intraprocess_delivery_once();  // after the files: they could set it too
  domain_id_ = config.domain_id;
  if (domain_id_ < 0) {
    const char* env = std::getenv("MAGLEV_DDS_DOMAIN");
    domain_id_ = env && *env ? std::atoi(env) : 0;
  }
  if (domain_id_ < 0 || domain_id_ > 232) {
    throw std::runtime_error("DDS domain id must be in 0..232, got " + std::to_string(domain_id_));
  }
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(config.participant_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no DDS participant profile named '" + config.participant_profile +
                             "' in the loaded profile files");
  }
  qos.name(config.name);
  identity_ = config.identity;
  if (identity_.empty()) {
    if (const char* env = std::getenv("MAGLEV_DDS_IDENTITY"); env && *env) identity_ = env;
  }
  if (!identity_.empty()) enable_security(qos, identity_);
  discovery_ = std::make_unique<DiscoveryHistory>();
  participant_ = factory->create_participant(static_cast<dds::DomainId_t>(domain_id_), qos,
                                             discovery_.get(), dds::StatusMask::none());
  if (participant_ == nullptr) {
    throw std::runtime_error(
        "could not create DDS participant (domain " + std::to_string(domain_id_) + ")" +
        (identity_.empty() ? std::string()
                           : " with the DDS Security identity " + identity_ +
                                 ": its certificate, key, permissions or the governance were "
                                 "refused (Fast DDS says why above)"));
  }
  const std::string partition = "rig/" + config.rig;
  dds::PublisherQos pub_qos = participant_->get_default_publisher_qos();
  pub_qos.partition().push_back(partition.c_str());
  publisher_ = participant_->create_publisher(pub_qos);
  dds::SubscriberQos sub_qos = participant_->get_default_subscriber_qos();
  sub_qos.partition().push_back(partition.c_str());
  subscriber_ = participant_->create_subscriber(sub_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error("could not create DDS publisher/subscriber for " + partition);
  }
  if (config.reannounce_after_stall) watch_thread_ = std::thread([this] { watch_for_stalls(); });
}

Participant::~Participant() {
  if (watch_thread_.joinable()) {
    {
      std::lock_guard lock(watch_mutex_);
      watch_stop_ = true;
    }
    watch_wake_.notify_all();
    watch_thread_.join();
  }
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::vector<std::string> Participant::discovery_history() const { return discovery_->lines(); }

PeerOrigin Participant::origin() const {
  PeerOrigin origin{};
  const auto& prefix = participant_->guid().guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), origin.begin());
  return origin;
}

std::string Participant::peer_name(const PeerOrigin& peer) const {
  if (peer == origin()) return name_;
  return discovery_->name_of(peer);
}

std::string Participant::peer_subject(const PeerOrigin& peer) const {
  return discovery_->subject_of(peer);
}

int Participant::watch_peers_lost(PeerLost on_lost) {
  return discovery_->watch(std::move(on_lost));
}
void Participant::unwatch_peers_lost(int handle) { discovery_->unwatch(handle); }

int Participant::watch_writers(WriterDiscovered on_writer) {
  return discovery_->watch_writers(std::move(on_writer));
}
void Participant::unwatch_writers(int handle) { discovery_->unwatch_writers(handle); }

std::string origin_text(const PeerOrigin& origin) {
  char text[3 * 12];
  for (std::size_t i = 0; i < origin.size(); ++i) {
    std::snprintf(text + 3 * i, 4, i + 1 < origin.size() ? "%02x." : "%02x", origin[i]);
  }
  return text;
}

std::size_t Participant::stalls_seen() const {
  std::lock_guard lock(watch_mutex_);
  return stalls_seen_;
}

void Participant::watch_for_stalls() {
  // Never at the loop's priority: a real-time process builds its participant under SCHED_FIFO.
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  StallWatch watch;
  std::unique_lock lock(watch_mutex_);
  watch.observe(seconds());
  while (!watch_wake_.wait_for(lock, std::chrono::milliseconds(100), [&] { return watch_stop_; })) {
    const double now_s = seconds();
    if (const double stall_s = watch.observe(now_s); stall_s > 0.0) {
      stalls_seen_ = watch.stalls();
      char line[160];
      std::snprintf(line, sizeof line,
                    "did not run for %.1f s (stopped or starved): re-announcing its endpoints in "
                    "1 s and 3 s for peers that dropped it meanwhile",
                    stall_s);
      std::fprintf(stderr, "%s: %s\n", name_.c_str(), line);
      discovery_->note(line);
    }
    if (watch.reannounce_due(now_s)) {
      lock.unlock();
      const Reannounced r = reannounce_endpoints();
      char line[160];
      std::snprintf(line, sizeof line, "re-announced %d writer(s) and %d reader(s), %d refused",
                    r.writers, r.readers, r.failed);
      std::fprintf(stderr, "%s: %s\n", name_.c_str(), line);
      discovery_->note(line);
      lock.lock();
    }
  }
}

Reannounced Participant::reannounce_endpoints() {
  std::lock_guard lock(endpoints_mutex_);
  Reannounced r;
  std::vector<dds::DataWriter*> writers;
  publisher_->get_datawriters(writers);
  // Never fatal: this runs on the watch thread of every process, the plant's too, where an
  // exception would end the process (transport/thread_guard.h); a refused endpoint is counted.
  auto reannounce = [&](auto* endpoint, int& done) {
    try {
      if (endpoint->set_qos(endpoint->get_qos()) == ReturnCode_t::RETCODE_OK) {
        ++done;
        return;
      }
    } catch (...) {
    }
    ++r.failed;
  };
  for (dds::DataWriter* w : writers) reannounce(w, r.writers);
  std::vector<dds::DataReader*> readers;
  subscriber_->get_datareaders(readers);
  for (dds::DataReader* reader : readers) reannounce(reader, r.readers);
  return r;
}

dds::DataWriter* Participant::create_writer(dds::Topic* topic, const dds::DataWriterQos& qos,
                                            dds::DataWriterListener* listener) {
  std::lock_guard lock(endpoints_mutex_);
  if (!security_enabled()) return publisher_->create_datawriter(topic, qos, listener);
  dds::DataWriterQos secured = qos;
  secured.data_sharing().off();  // Fast DDS 2.9 refuses data sharing on a protected topic
  return publisher_->create_datawriter(topic, secured, listener);
}

dds::DataReader* Participant::create_reader(dds::Topic* topic, const std::string& profile,
                                            dds::DataReaderListener* listener) {
  std::lock_guard lock(endpoints_mutex_);
  if (!security_enabled()) {
    return subscriber_->create_datareader_with_profile(topic, profile, listener);
  }
  dds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    return nullptr;
  }
  qos.data_sharing().off();
  return subscriber_->create_datareader(topic, qos, listener);
}

void Participant::delete_writer(dds::DataWriter* writer) {
  std::lock_guard lock(endpoints_mutex_);
  publisher_->delete_datawriter(writer);
}

void Participant::delete_reader(dds::DataReader* reader) {
  std::lock_guard lock(endpoints_mutex_);
  subscriber_->delete_datareader(reader);
}

dds::Topic* Participant::topic(std::string_view name, dds::TypeSupport type) {
  std::lock_guard lock(topics_mutex_);
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  const std::string type_name = type.get_type_name();
  if (participant_->find_type(type_name).empty()) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("could not register DDS type " + type_name);
    }
  }
  dds::Topic* topic =
      participant_->create_topic(std::string(name), type_name, dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw std::runtime_error("could not create DDS topic " + std::string(name));
  }
  topics_.emplace(std::string(name), topic);
  return topic;
}

}  // namespace maglev::transport
