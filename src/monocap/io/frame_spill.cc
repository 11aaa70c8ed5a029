#include "monocap/io/frame_spill.h"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>

#include "monocap/io/atomic_file.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

void PutBytes(std::vector<char>* out, const void* bytes, size_t size) {
  const size_t at = out->size();
  out->resize(at + size);
  if (size > 0) std::memcpy(out->data() + at, bytes, size);
}

template <typename T>
void Put(std::vector<char>* out, const T& value) {
  PutBytes(out, &value, sizeof(T));
}

// Reads values back from a record; false past its end.
class RecordReader {
 public:
  RecordReader(const char* data, size_t size) : data_(data), left_(size) {}
  template <typename T>
  bool Get(T* value) {
    if (left_ < sizeof(T)) return false;
    std::memcpy(value, data_, sizeof(T));
    data_ += sizeof(T);
    left_ -= sizeof(T);
    return true;
  }
  bool GetString(std::string* text, size_t size) {
    if (left_ < size) return false;
    text->assign(data_, size);
    data_ += size;
    left_ -= size;
    return true;
  }
  bool AtEnd() const { return left_ == 0; }

 private:
  const char* data_;
  size_t left_;
};

void Encode(const LiftedFrame& frame, std::vector<char>* out) {
  out->clear();
  Put(out, std::uint32_t{0});  // the record's length, set below
  Put(out, std::int32_t{frame.index});
  Put(out, frame.root_scale);
  for (const JointEstimate& e : frame.joints) {
    Put(out, std::uint8_t{e.valid});
    Put(out, e.image.x());
    Put(out, e.image.y());
    Put(out, e.camera.x());
    Put(out, e.camera.y());
    Put(out, e.camera.z());
    Put(out, e.scale);
    Put(out, e.dz);
    Put(out, std::int32_t{e.sign});
    Put(out, static_cast<std::uint32_t>(e.rule.size()));
    PutBytes(out, e.rule.data(), e.rule.size());
    Put(out, e.margin);
    Put(out, std::uint8_t{e.clamped});
    Put(out, e.confidence);
  }
  for (const EulerZYX& a : frame.angles) {
    Put(out, a.alpha);
    Put(out, a.beta);
    Put(out, a.gamma);
  }
  const auto length = static_cast<std::uint32_t>(out->size() - sizeof(std::uint32_t));
  std::memcpy(out->data(), &length, sizeof(length));
}

bool Decode(const char* data, size_t size, LiftedFrame* frame) {
  RecordReader in(data, size);
  std::int32_t index = 0;
  if (!in.Get(&index) || !in.Get(&frame->root_scale)) return false;
  frame->index = index;
  for (JointEstimate& e : frame->joints) {
    std::uint8_t valid = 0, clamped = 0;
    std::int32_t sign = 0;
    std::uint32_t rule_size = 0;
    double x = 0, y = 0, cx = 0, cy = 0, cz = 0;
    if (!(in.Get(&valid) && in.Get(&x) && in.Get(&y) && in.Get(&cx) && in.Get(&cy) &&
          in.Get(&cz) && in.Get(&e.scale) && in.Get(&e.dz) && in.Get(&sign) &&
          in.Get(&rule_size) && in.GetString(&e.rule, rule_size) && in.Get(&e.margin) &&
          in.Get(&clamped) && in.Get(&e.confidence)))
      return false;
    e.valid = valid != 0;
    e.image = Eigen::Vector2d(x, y);
    e.camera = Eigen::Vector3d(cx, cy, cz);
    e.sign = sign;
    e.clamped = clamped != 0;
  }
  for (EulerZYX& a : frame->angles)
    if (!(in.Get(&a.alpha) && in.Get(&a.beta) && in.Get(&a.gamma))) return false;
  return in.AtEnd();
}

std::string ErrnoText() { return std::strerror(errno); }

}  // namespace

LiftedFrameSource LiftedFrameSource::Of(const std::vector<LiftedFrame>& frames) {
  LiftedFrameSource source;
  source.size = frames.size();
  source.for_each = [&frames](const std::function<void(const LiftedFrame&)>& f) {
    for (const LiftedFrame& frame : frames) f(frame);
  };
  return source;
}

LiftedFrameSpill::LiftedFrameSpill(const fs::path& folder)
    : path_(TemporaryPathBeside(folder / "frames.spill")),
      live_(std::make_unique<LiveFile>(path_)) {
  file_ = std::fopen(path_.c_str(), "wbx");
  if (file_ == nullptr)
    ThrowInputError("cannot create the temporary file ", path_.string(), ": ", ErrnoText());
}

LiftedFrameSpill::~LiftedFrameSpill() {
  if (file_ != nullptr) std::fclose(file_);
  std::error_code ignored;
  fs::remove(path_, ignored);
}

void LiftedFrameSpill::Add(const LiftedFrame& frame) {
  Encode(frame, &record_);
  if (std::fwrite(record_.data(), 1, record_.size(), file_) != record_.size())
    ThrowInputError("cannot write the temporary file ", path_.string(), ": ", ErrnoText());
  ++size_;
}

void LiftedFrameSpill::Flush() {
  if (std::fflush(file_) != 0)
    ThrowInputError("cannot write the temporary file ", path_.string(), ": ", ErrnoText());
}

LiftedFrameSource LiftedFrameSpill::Source() {
  LiftedFrameSource source;
  source.size = size_;
  source.for_each = [this, count = size_](const std::function<void(const LiftedFrame&)>& f) {
    Flush();
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(path_.c_str(), "rb"),
                                                        &std::fclose);
    if (!in) ThrowInputError("cannot read the temporary file ", path_.string(), ": ", ErrnoText());
    std::vector<char> record;
    LiftedFrame frame;
    for (size_t i = 0; i < count; ++i) {
      std::uint32_t length = 0;
      bool ok = std::fread(&length, sizeof(length), 1, in.get()) == 1;
      if (ok) {
        record.resize(length);
        ok = std::fread(record.data(), 1, length, in.get()) == length &&
             Decode(record.data(), length, &frame);
      }
      if (!ok)
        ThrowInputError("cannot read the temporary file ", path_.string(), ": frame ", i,
                        " of ", count, " is not as written");
      f(frame);
    }
  };
  return source;
}

}  // namespace monocap
