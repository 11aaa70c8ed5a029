// make_seeds OUTDIR: writes a seed corpus for every fuzz target, made by the
// project's own code (a few frames of the built-in arm spiral through the
// virtual camera, and our writers), plus libFuzzer dictionaries:
//   OUTDIR/<target>/<name>   seeds (fuzz_bvh, fuzz_keypoints_json, ...)
//   OUTDIR/json.dict, OUTDIR/bvh.dict
// Nothing comes from outside the project. Seeds are kept small (a few
// frames) so that the fuzzer's mutations stay cheap.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/eval/synthetic_motion.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/io/asf_amc.h"
#include "monocap/io/bvh.h"
#include "monocap/io/init_io.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/io/skeleton_io.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace monocap;

namespace {

fs::path g_out;

void Write(const std::string& target, const std::string& name, const std::string& text) {
  const fs::path dir = g_out / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << text;
}

ProjectedMotion Projected(int frames, double noise_px) {
  ArmSpiralOptions a;
  a.frames = frames;
  a.lead_in_frames = 1;
  VirtualCameraOptions c;
  c.noise_px = noise_px;
  return ProjectMotion(MakeArmSpiralMotion(a), c);
}

// Our joints -> OpenPose BODY_25 / COCO-18 and COCO-17 indices (docs/formats.md);
// -1: derived (chest) or not a direct source.
int OpenPoseIndex(int joint, bool body25) {
  const std::string n(JointName(joint));
  if (n == "pelvis") return body25 ? 8 : -1;
  if (n == "neck_base") return 1;
  if (n == "right_shoulder") return 2;
  if (n == "right_elbow") return 3;
  if (n == "right_wrist") return 4;
  if (n == "left_shoulder") return 5;
  if (n == "left_elbow") return 6;
  if (n == "left_wrist") return 7;
  if (n == "right_hip") return body25 ? 9 : 8;
  if (n == "right_knee") return body25 ? 10 : 9;
  if (n == "right_ankle") return body25 ? 11 : 10;
  if (n == "left_hip") return body25 ? 12 : 11;
  if (n == "left_knee") return body25 ? 13 : 12;
  if (n == "left_ankle") return body25 ? 14 : 13;
  if (n == "head") return 0;  // as the nose
  return -1;
}

int Coco17Index(int joint) {
  const std::string n(JointName(joint));
  const char* names[] = {"head", nullptr, nullptr, nullptr, nullptr, "left_shoulder",
                         "right_shoulder", "left_elbow", "right_elbow", "left_wrist",
                         "right_wrist", "left_hip", "right_hip", "left_knee", "right_knee",
                         "left_ankle", "right_ankle"};
  for (int i = 0; i < 17; ++i)
    if (names[i] && n == names[i]) return i;
  return -1;
}

json Triples(const Keypoints2D& joints, int count, int (*index)(int, bool), bool body25,
             double scale = 1.0) {
  std::vector<double> v(3 * count, 0.0);
  for (int j = 0; j < kNumJoints; ++j) {
    const int i = index(j, body25);
    if (i < 0 || !joints[j]) continue;
    v[3 * i] = joints[j]->px.x() * scale;
    v[3 * i + 1] = joints[j]->px.y() * scale;
    v[3 * i + 2] = joints[j]->confidence;
  }
  return v;
}

int Coco17(int joint, bool) { return Coco17Index(joint); }

void KeypointSeeds(const ProjectedMotion& pm) {
  Write("fuzz_keypoints_json", "arm_spiral_3", KeypointsToJson(pm.keypoints).dump());
  KeypointSequence sparse = pm.keypoints;
  for (size_t i = 0; i < sparse.frames.size(); ++i) {
    sparse.frames[i].index = static_cast<int>(10 * i + 3);
    sparse.frames[i].joints[i % kNumJoints].reset();
    if (sparse.frames[i].joints[5]) sparse.frames[i].joints[5]->confidence = 0.5;
  }
  Write("fuzz_keypoints_json", "sparse_missing", KeypointsToJson(sparse).dump(1));
  KeypointSequence one = pm.keypoints;
  one.frames.resize(1);
  json j = KeypointsToJson(one);
  j["frames"][0]["joints"]["head"] = nullptr;
  j["frames"][0].erase("index");
  j.erase("fps");
  Write("fuzz_keypoints_json", "one_frame_defaults", j.dump());
}

void OpenPoseSeeds(const ProjectedMotion& pm) {
  const Keypoints2D& f = pm.keypoints.frames[0].joints;
  json person25 = {{"person_id", {-1}}, {"pose_keypoints_2d", Triples(f, 25, OpenPoseIndex, true)}};
  json small = {{"person_id", {-1}},
                {"pose_keypoints_2d", Triples(f, 25, OpenPoseIndex, true, 0.3)}};
  Write("fuzz_openpose_json", "body25_one",
        json({{"version", 1.3}, {"people", {person25}}}).dump());
  Write("fuzz_openpose_json", "body25_two_people",
        json({{"version", 1.3}, {"people", {small, person25}}}).dump());
  json person18 = {{"person_id", {-1}}, {"pose_keypoints_2d", Triples(f, 18, OpenPoseIndex, false)}};
  Write("fuzz_openpose_json", "coco18_one",
        json({{"version", 1.3}, {"people", {person18}}}).dump());
  Write("fuzz_openpose_json", "nobody", json({{"version", 1.3}, {"people", json::array()}}).dump());
  json empty = {{"person_id", {-1}}, {"pose_keypoints_2d", json::array()}};
  Write("fuzz_openpose_json", "empty_person", json({{"people", {empty}}}).dump());
}

void CocoSeeds(const ProjectedMotion& pm) {
  json images = json::array(), annotations = json::array(), results = json::array();
  for (size_t i = 0; i < pm.keypoints.frames.size(); ++i) {
    const Keypoints2D& f = pm.keypoints.frames[i].joints;
    json kp = Triples(f, 17, Coco17, false);
    json ann_kp = kp;
    for (size_t v = 2; v < ann_kp.size(); v += 3) ann_kp[v] = ann_kp[v].get<double>() > 0 ? 2 : 0;
    const int id = static_cast<int>(i) + 1;
    images.push_back({{"id", id}, {"width", 640}, {"height", 480},
                      {"file_name", std::to_string(id) + ".jpg"}});
    annotations.push_back({{"image_id", id}, {"category_id", 1}, {"iscrowd", 0},
                           {"num_keypoints", 15}, {"keypoints", ann_kp}});
    results.push_back({{"image_id", id}, {"category_id", 1}, {"keypoints", kp}, {"score", 0.9}});
  }
  Write("fuzz_coco_json", "dataset",
        json({{"images", images}, {"annotations", annotations}}).dump());
  json string_ids = json({{"annotations", annotations}});
  for (auto& a : string_ids["annotations"]) a["image_id"] = "img" + a["image_id"].dump();
  Write("fuzz_coco_json", "dataset_string_ids", string_ids.dump());
  Write("fuzz_coco_json", "results", results.dump());
}

// MMPose instances of frame i: keypoints [[x, y]...] and keypoint_scores.
json MmposeInstances(const ProjectedMotion& pm, size_t i, int points = 17) {
  const json kp = Triples(pm.keypoints.frames[i].joints, 17, Coco17, false);
  json xy = json::array(), scores = json::array();
  for (int p = 0; p < points; ++p) {
    xy.push_back(p < 17 ? json::array({kp[3 * p], kp[3 * p + 1]}) : json::array({1.0, 2.0}));
    scores.push_back(p < 17 ? kp[3 * p + 2] : json(0.5));
  }
  // The performer (track id 1) and a bystander 100 px to its right (id 2):
  // the ids are trusted and decide.
  json bystander = xy;
  for (auto& point : bystander) point[0] = point[0].get<double>() + 100;
  return json::array({{{"keypoints", xy}, {"keypoint_scores", scores},
                       {"bbox", {{10.0, 20.0, 300.0, 400.0}}}, {"bbox_score", 0.9},
                       {"track_id", 1}},
                      {{"keypoints", bystander}, {"keypoint_scores", scores},
                       {"bbox", {{110.0, 20.0, 400.0, 400.0}}}, {"bbox_score", 0.8},
                       {"track_id", 2}}});
}

void MmposeSeeds(const ProjectedMotion& pm) {
  json video = json::array();
  for (size_t i = 0; i < pm.keypoints.frames.size(); ++i)
    video.push_back({{"frame_id", i}, {"instances", MmposeInstances(pm, i, i == 1 ? 26 : 17)}});
  Write("fuzz_mmpose_json", "video", video.dump());
  Write("fuzz_mmpose_json", "image", MmposeInstances(pm, 0, 133).dump());
  // COCO's point names, as MMPose's dataset description lists them.
  const char* coco[17] = {"nose",         "left_eye",       "right_eye",   "left_ear",
                          "right_ear",    "left_shoulder",  "right_shoulder", "left_elbow",
                          "right_elbow",  "left_wrist",     "right_wrist", "left_hip",
                          "right_hip",    "left_knee",      "right_knee",  "left_ankle",
                          "right_ankle"};
  json names = json::object();
  for (int p = 0; p < 17; ++p) names[std::to_string(p)] = coco[p];
  json demo_video = video;
  for (auto& frame : demo_video) frame["frame_id"] = frame["frame_id"].get<int>() + 1;
  const json meta = {{"dataset_name", "coco"}, {"num_keypoints", 17}, {"keypoint_id2name", names}};
  Write("fuzz_mmpose_json", "demo_video",
        json({{"meta_info", meta}, {"instance_info", demo_video}}).dump());
  Write("fuzz_mmpose_json", "demo_image",
        json({{"meta_info", meta}, {"instance_info", MmposeInstances(pm, 2)}}).dump());
}

void OpenPifPafSeeds(const ProjectedMotion& pm) {
  // An image's annotations ([x, y, c] triples, 0, 0, 0 where not found),
  // the performer and a bystander 100 px to its right; and a video's lines
  // (frame from 1) with a tracking decoder's id_, COCO-WholeBody's 133 on one.
  const auto annotations = [&](size_t i, int points, bool ids) {
    json kp = Triples(pm.keypoints.frames[i].joints, 17, Coco17, false);
    for (int p = 17; p < points; ++p) kp.insert(kp.end(), {1.0, 2.0, 0.5});
    json bystander = kp;
    for (size_t k = 0; k < 51; k += 3)
      if (bystander[k + 2].get<double>() > 0) bystander[k] = bystander[k].get<double>() + 100;
    json a = {{"keypoints", kp}, {"bbox", {10.0, 20.0, 300.0, 400.0}}, {"score", 0.9},
              {"category_id", 1}};
    json b = {{"keypoints", bystander}, {"bbox", {110.0, 20.0, 300.0, 400.0}}, {"score", 0.8},
              {"category_id", 1}};
    if (ids) {
      a["id_"] = 1;
      b["id_"] = 2;
    }
    return json::array({a, b});
  };
  Write("fuzz_openpifpaf_json", "image", annotations(0, 17, false).dump());
  std::string lines;
  for (size_t i = 0; i < pm.keypoints.frames.size(); ++i)
    lines += json({{"frame", i + 1}, {"predictions", annotations(i, i == 1 ? 133 : 17, true)}})
                 .dump() + "\n";
  Write("fuzz_openpifpaf_json", "video", lines);
}

void YoloSeeds(const ProjectedMotion& pm) {
  // Ultralytics' save_txt lines: class, box, 17 points normalised, then the
  // box's confidence and a track id where asked for.
  const auto line = [&](size_t i, bool confidences, const std::string& tail) {
    const json kp = Triples(pm.keypoints.frames[i].joints, 17, Coco17, false);
    std::string out = "0 0.5 0.5 0.3 0.8";
    for (int p = 0; p < 17; ++p) {
      out += " " + std::to_string(kp[3 * p].get<double>() / 640) + " " +
             std::to_string(kp[3 * p + 1].get<double>() / 480);
      if (confidences) out += " " + std::to_string(kp[3 * p + 2].get<double>());
    }
    return out + tail + "\n";
  };
  Write("fuzz_yolo_txt", "one", line(0, true, ""));
  Write("fuzz_yolo_txt", "two_conf_id", line(1, true, " 0.91 3") + line(2, true, " 0.5 4"));
  Write("fuzz_yolo_txt", "no_confidences_id", line(2, false, " 7"));
}

void SkeletonSeeds(const ProjectedMotion& pm) {
  Write("fuzz_skeleton_json", "metric", SkeletonToJson(pm.skeleton).dump(2));
  Write("fuzz_skeleton_json", "relative", SkeletonToJson(Skeleton()).dump());
  json h = SkeletonToJson(Skeleton());
  h["height_m"] = 1.75;
  h["lengths"].erase("neck");
  Write("fuzz_skeleton_json", "relative_height", h.dump());
  json s = {{"units", "relative"},
            {"lengths", {{"left_leg", 1.0}}},
            {"scale", {{"segment", "right_lower_arm"}, {"length_m", 0.26}}}};
  Write("fuzz_skeleton_json", "relative_scale", s.dump());
}

void InitSeeds(const ProjectedMotion& pm) {
  InitFile init;
  init.width = pm.keypoints.width;
  init.height = pm.keypoints.height;
  init.frame = 0;
  for (int j = 0; j < kNumJoints; ++j) init.joints[j] = pm.image_truth[0][j];
  Write("fuzz_init_json", "no_widths", InitToJson(init).dump());
  for (int s = 0; s < kNumSegments; s += 2) init.widths[s] = 10.0 + s;
  init.frame = 7;
  Write("fuzz_init_json", "widths", InitToJson(init).dump(1));
}

void PosesSeeds(const ProjectedMotion& pm) {
  LiftResult truth;
  truth.frames = pm.TruthFrames();
  truth.summary.frames = static_cast<int>(truth.frames.size());
  PosesMetadata meta;
  meta.source = "arm spiral";
  meta.camera = pm.camera;
  meta.skeleton = pm.skeleton;
  meta.projection_model = "perspective";
  meta.sign_policy = "truth";
  meta.root_scale_mode = "truth";
  Write("fuzz_poses_json", "truth_3", PosesToJson(truth, meta).dump());
  LiftResult one = truth;
  one.frames.resize(1);
  one.frames[0].joints[kNumJoints - 1].valid = false;
  meta.complete = false;
  Write("fuzz_poses_json", "one_invalid_joint", PosesToJson(one, meta).dump(1));
}

void BvhSeeds(const ProjectedMotion& pm) {
  const std::vector<LiftedFrame> frames = pm.TruthFrames();
  Write("fuzz_bvh", "export_3", FormatBvh(BvhFromLifted(frames, pm.skeleton, 30.0)));
  Write("fuzz_bvh", "export_1",
        FormatBvh(BvhFromLifted({frames.front()}, pm.skeleton, 120.0)));
}

// A CMU-like ASF (the bones AsfMappedJointPositions needs) and a short AMC,
// written here from the format (io/asf_amc.h); the fuzz input is ASF, NUL, AMC.
void AsfAmcSeeds() {
  struct Bone {
    const char* name;
    const char* parent;
    const char* direction;
    double length;
    const char* dof;
  };
  const Bone bones[] = {
      {"lhipjoint", "root", "0.6 -0.7 0.3", 2.4, ""},
      {"lfemur", "lhipjoint", "0.34 -0.94 0", 7.1, "rx ry rz"},
      {"ltibia", "lfemur", "0.34 -0.94 0", 7.3, "rx"},
      {"rhipjoint", "root", "-0.6 -0.7 0.3", 2.4, ""},
      {"rfemur", "rhipjoint", "-0.34 -0.94 0", 7.1, "rx ry rz"},
      {"rtibia", "rfemur", "-0.34 -0.94 0", 7.3, "rx"},
      {"lowerback", "root", "0 1 0", 2.0, "rx ry rz"},
      {"upperback", "lowerback", "0 1 0", 2.0, "rx ry rz"},
      {"thorax", "upperback", "0 1 0", 2.0, "rx ry rz"},
      {"lowerneck", "thorax", "0 1 0", 1.5, "rx ry rz"},
      {"upperneck", "lowerneck", "0 1 0", 1.5, "rx ry rz"},
      {"lclavicle", "thorax", "1 0.2 0", 3.5, "ry rz"},
      {"lhumerus", "lclavicle", "1 0 0", 5.0, "rx ry rz"},
      {"lradius", "lhumerus", "1 0 0", 3.4, "rx"},
      {"rclavicle", "thorax", "-1 0.2 0", 3.5, "ry rz"},
      {"rhumerus", "rclavicle", "-1 0 0", 5.0, "rx ry rz"},
      {"rradius", "rhumerus", "-1 0 0", 3.4, "rx"},
  };
  std::string asf =
      ":version 1.10\n:name seed\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n"
      ":documentation\n  written by fuzz/make_seeds\n"
      ":root\n   order TX TY TZ RX RY RZ\n   axis XYZ\n   position 0 0 0\n   orientation 0 0 0\n"
      ":bonedata\n";
  int id = 1;
  for (const Bone& b : bones) {
    asf += "  begin\n    id " + std::to_string(id++) + "\n    name " + b.name + "\n    direction " +
           b.direction + "\n    length " + std::to_string(b.length) + "\n    axis 0 0 0 XYZ\n";
    if (*b.dof) {
      asf += std::string("    dof ") + b.dof + "\n    limits";
      for (const char* c = b.dof; *c; ++c)
        if (*c == ' ') asf += " (-180.0 180.0)\n          ";
      asf += " (-180.0 180.0)\n";
    }
    asf += "  end\n";
  }
  asf += ":hierarchy\n  begin\n";
  // One line per parent, listing its children.
  std::vector<std::string> parents = {"root"};
  for (const Bone& b : bones) parents.push_back(b.name);
  for (const std::string& p : parents) {
    std::string line;
    for (const Bone& b : bones)
      if (p == b.parent) line += std::string(" ") + b.name;
    if (!line.empty()) asf += "    " + p + line + "\n";
  }
  asf += "  end\n";
  std::string amc = "# seed\n:FULLY-SPECIFIED\n:DEGREES\n";
  for (int f = 1; f <= 3; ++f) {
    amc += std::to_string(f) + "\nroot " + std::to_string(0.5 * f) + " 17.0 -3.0 " +
           std::to_string(2.0 * f) + " 10.0 -5.0\n";
    for (const Bone& b : bones) {
      if (!*b.dof) continue;
      amc += b.name;
      int k = 0;
      for (const char* c = b.dof; *c; ++c)
        if (*c == 'r') amc += " " + std::to_string(3.0 * f + 7.0 * k++);
      amc += "\n";
    }
  }
  Write("fuzz_asf_amc", "cmu_like", asf + std::string(1, '\0') + amc);
  Write("fuzz_asf_amc", "asf_only", asf);
  std::string radians = amc;
  radians.replace(radians.find(":DEGREES"), 8, ":RADIANS");
  Write("fuzz_asf_amc", "radians", asf + std::string(1, '\0') + radians);
}

void Dictionaries() {
  std::set<std::string> words = {"\"frames\"", "\"index\"", "\"joints\"", "\"image_size\"",
      "\"fps\"", "\"people\"", "\"pose_keypoints_2d\"", "\"person_id\"", "\"version\"",
      "\"images\"", "\"annotations\"", "\"image_id\"", "\"keypoints\"", "\"score\"", "\"id\"",
      "\"width\"", "\"height\"", "\"iscrowd\"", "\"num_keypoints\"", "\"category_id\"",
      "\"lengths\"", "\"units\"", "\"m\"", "\"relative\"", "\"height_m\"", "\"scale\"",
      "\"segment\"", "\"length_m\"", "\"frame\"", "\"widths\"", "\"metadata\"", "\"image\"",
      "\"camera\"", "\"dz\"", "\"sign\"", "\"rule\"", "\"margin\"", "\"clamped\"", "\"valid\"",
      "\"segments\"", "\"euler_zyx_deg\"", "\"root_scale\"", "\"confidence\"", "\"complete\"",
      "\"frame_id\"", "\"instances\"", "\"keypoint_scores\"", "\"bbox\"", "\"bbox_score\"",
      "\"track_id\"", "\"meta_info\"", "\"instance_info\"", "\"keypoint_id2name\"",
      "\"dataset_name\"", "\"nose\"",
      "null", "true", "false", "1e999", "-1e999", "-0", "1e-320", "18446744073709551616",
      "9223372036854775807", "-9223372036854775809", "2147483648", "[]", "{}", "\"\\u0000\"",
      "\"\\ud800\""};
  for (int j = 0; j < kNumJoints; ++j) words.insert("\"" + std::string(JointName(j)) + "\"");
  for (int s = 0; s < kNumSegments; ++s) words.insert("\"" + std::string(SegmentName(s)) + "\"");
  auto escape = [](const std::string& w) {
    std::string e;
    for (char c : w) {
      if (c == '"' || c == '\\') {
        e += '\\';
        e += c;
      } else if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02X", static_cast<unsigned char>(c));
        e += hex;
      } else {
        e += c;
      }
    }
    return e;
  };
  std::ofstream json_dict(g_out / "json.dict");
  for (const auto& w : words) json_dict << "\"" << escape(w) << "\"\n";
  std::ofstream asf_dict(g_out / "asf.dict");
  for (const char* w : {":version", ":name", ":units", ":documentation", ":root", ":bonedata",
                        ":hierarchy", "begin", "end", "id", "name", "direction", "length",
                        "axis", "dof", "limits", "order", "position", "orientation", "mass",
                        "angle", "deg", "rad", "XYZ", "ZYX", "TX", "TY", "TZ", "RX", "RY", "RZ",
                        "rx", "ry", "rz", "tx", "ty", "tz", "l", ":FULLY-SPECIFIED", ":DEGREES",
                        ":RADIANS", "root", "(-180.0 180.0)", "nan", "inf", "1e999"})
    asf_dict << "\"" << escape(w) << "\"\n";
  std::ofstream yolo_dict(g_out / "yolo.dict");
  for (const std::string& w :
       {std::string(" "), std::string("\n"), std::string("\r\n"), std::string("\t"),
        std::string("0"), std::string("1"), std::string("0.5"), std::string("-1"),
        std::string("1e308"), std::string("1e999"), std::string("nan"), std::string("inf"),
        std::string("-0"), std::string("9223372036854775807"), std::string("18446744073709551616"),
        std::string("0x1p3"), std::string(1, '\0'), std::string(1, '\xff')})
    yolo_dict << "\"" << escape(w) << "\"\n";
  std::ofstream bvh_dict(g_out / "bvh.dict");
  for (const char* w : {"HIERARCHY", "ROOT", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "MOTION",
                        "Frames:", "Frame Time:", "Xposition", "Yposition", "Zposition",
                        "Xrotation", "Yrotation", "Zrotation", "{", "}", "nan", "inf", "1e999",
                        "-0", "0.0333333", "2147483648", "\r\n", "\t"})
    bvh_dict << "\"" << escape(w) << "\"\n";
  for (int j = 0; j < kNumJoints; ++j) bvh_dict << "\"" << JointName(j) << "\"\n";
}

// Every seed must be accepted by its parser, else it teaches the fuzzer little.
int VerifySeeds() {
  const KeypointReadOptions o = [] {
    KeypointReadOptions r;
    r.image_width = 640;
    r.image_height = 480;
    return r;
  }();
  int bad = 0;
  for (const auto& dir : fs::directory_iterator(g_out)) {
    if (!dir.is_directory()) continue;
    const std::string target = dir.path().filename().string();
    for (const auto& file : fs::directory_iterator(dir.path())) {
      std::ifstream in(file.path(), std::ios::binary);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const std::string src = file.path().string();
      try {
        if (target == "fuzz_bvh") {
          (void)ParseBvh(text, src);
          continue;
        }
        if (target == "fuzz_openpifpaf_json") {
          (void)OpenPifPafKeypointsFromText(text, "seed_000001.jpg.predictions.json", o);
          continue;
        }
        if (target == "fuzz_yolo_txt") {
          (void)YoloKeypointsFromText(text, "/nonexistent-monocap-fuzz/labels/clip_3.txt", o);
          continue;
        }
        if (target == "fuzz_asf_amc") {
          const size_t nul = text.find('\0');
          const AsfSkeleton asf = ParseAsf(text.substr(0, nul), src);
          if (nul != std::string::npos) {
            const AmcMotion amc = ParseAmc(text.substr(nul + 1), src, asf);
            (void)AsfMappedJointPositions(asf, amc.frames.at(0));
          }
          continue;
        }
        const json j = ParseJsonText(text, src);
        if (target == "fuzz_keypoints_json") (void)KeypointsFromJson(j, src, o);
        else if (target == "fuzz_openpose_json") (void)OpenPoseFrameFromJson(j, src, 0, 640, 480, o);
        else if (target == "fuzz_coco_json") (void)CocoKeypointsFromJson(j, src, o);
        else if (target == "fuzz_mmpose_json") (void)MmposeKeypointsFromJson(j, "seed_000001.json", o);
        else if (target == "fuzz_skeleton_json") (void)SkeletonFromJson(j, src);
        else if (target == "fuzz_init_json") (void)InitFromJson(j, src);
        else if (target == "fuzz_poses_json") (void)PosesFromJson(j, src);
      } catch (const std::exception& e) {
        std::cerr << "make_seeds: seed rejected by its parser: " << e.what() << "\n";
        ++bad;
      }
    }
  }
  return bad;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds OUTDIR\n";
    return 2;
  }
  g_out = argv[1];
  fs::create_directories(g_out);
  const ProjectedMotion pm = Projected(3, 0.5);
  KeypointSeeds(pm);
  OpenPoseSeeds(pm);
  CocoSeeds(pm);
  MmposeSeeds(pm);
  YoloSeeds(pm);
  OpenPifPafSeeds(pm);
  SkeletonSeeds(pm);
  InitSeeds(pm);
  PosesSeeds(pm);
  BvhSeeds(pm);
  AsfAmcSeeds();
  Dictionaries();
  if (VerifySeeds() != 0) return 1;
  std::cout << "make_seeds: wrote seeds and dictionaries in " << g_out.string() << "\n";
  return 0;
}
