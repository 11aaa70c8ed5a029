#include "monocap/io/json_scan.h"

#include <cstddef>

#include <nlohmann/json.hpp>

namespace monocap {
namespace {

class TopLevelSax : public nlohmann::json_sax<nlohmann::json> {
 public:
  explicit TopLevelSax(JsonTopLevel* out) : out_(out) {}

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override {
    out_->object = out_->object || depth_ == 0;
    ++depth_;
    return true;
  }
  bool key(string_t& k) override {
    if (depth_ == 1) out_->keys.insert(k);
    return true;
  }
  bool end_object() override {
    --depth_;
    return true;
  }
  bool start_array(std::size_t) override {
    if (depth_ == 0) {
      out_->array = true;
      return false;  // enough to tell
    }
    ++depth_;
    return true;
  }
  bool end_array() override {
    --depth_;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  JsonTopLevel* out_;
  int depth_ = 0;
};

}  // namespace

JsonTopLevel ScanJsonTopLevel(std::istream& in) {
  JsonTopLevel out;
  TopLevelSax sax(&out);
  out.complete = nlohmann::json::sax_parse(in, &sax);
  return out;
}

JsonTopLevel ScanJsonTopLevel(const std::string& text) {
  JsonTopLevel out;
  TopLevelSax sax(&out);
  out.complete = nlohmann::json::sax_parse(text, &sax);
  return out;
}

}  // namespace monocap
