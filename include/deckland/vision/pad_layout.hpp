// deckland/vision/pad_layout.hpp — where each tag of the landing pad is.
//
// A layout is data: a fixed-capacity list of tags, each with its id, the edge
// length of its black border (what libapriltag's pose calls the tag size, m)
// and `platform_T_tag` (frames in core/frames.hpp: platform x toward the bow,
// y to starboard, z down into the deck; tag x right, y down, z into the tag).
// Every tag is validated when it is added; a layout built from a list records
// the first failure in `status()` and `error_index()`.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "deckland/core/assert.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/core/span.hpp"
#include "deckland/core/static_vector.hpp"
#include "deckland/core/status.hpp"
#include "deckland/core/types.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland {

template <typename Scalar_ = double>
struct TagSpec {
  using Scalar = Scalar_;
  int id = -1;                                                        ///< id in the tag family, >= 0
  Scalar size_m = Scalar(0);                                          ///< black-border edge, m, > 0
  Transform3<Scalar> platform_T_tag = Transform3<Scalar>::Identity();  ///< pose of the tag on the pad
};

template <typename Scalar_ = double, std::size_t Capacity_ = 32>
class PadLayout {
 public:
  using Scalar = Scalar_;
  static constexpr std::size_t Capacity = Capacity_;
  using Spec = TagSpec<Scalar>;

  PadLayout() noexcept = default;
  /// Adds every tag of `tags` in order; the first failure is kept in status().
  explicit PadLayout(Span<Spec> tags) noexcept {
    for (std::size_t i = 0; i < tags.size(); ++i) {
      const Status s = add(tags[i]);
      if (s != Status::Ok && status_ == Status::Ok) {
        status_ = s;
        error_index_ = static_cast<int>(i);
      }
    }
  }

  /// Validates and appends one tag. Returns DuplicateTagId, InvalidArgument
  /// (negative id, size not finite and > 0), NonFinite (translation),
  /// InvalidRotation (rotation not orthonormal with det +1, tolerance 1e-4) or
  /// CapacityExceeded; the layout is unchanged on failure.
  [[nodiscard]] Status add(const Spec& tag) noexcept {
    if (tag.id < 0 || !std::isfinite(tag.size_m) || !(tag.size_m > Scalar(0))) return Status::InvalidArgument;
    if (!tag.platform_T_tag.translation().allFinite()) return Status::NonFinite;
    if (!is_rotation<Scalar>(tag.platform_T_tag.linear(), Scalar(1e-4))) return Status::InvalidRotation;
    if (index_of(tag.id) >= 0) return Status::DuplicateTagId;
    Spec clean = tag;
    clean.platform_T_tag.linear() = project_to_rotation<Scalar>(tag.platform_T_tag.linear());
    if (!tags_.push_back(clean)) return Status::CapacityExceeded;
    tag_T_platform_[tags_.size() - 1] = inverse<Scalar>(clean.platform_T_tag);
    return Status::Ok;
  }

  /// Adds a tag given as position (m) and orientation quaternion (w, x, y, z)
  /// of the tag in the platform frame, both in deckland's frames. The
  /// quaternion is normalised; a zero or non-finite one is InvalidRotation.
  [[nodiscard]] Status add(int id, Scalar size_m, Scalar x, Scalar y, Scalar z, Scalar qw, Scalar qx, Scalar qy,
                           Scalar qz) noexcept {
    const Quat<Scalar> q(qw, qx, qy, qz);
    const Scalar n = q.norm();
    if (!std::isfinite(n) || n < Scalar(1e-6)) return Status::InvalidRotation;
    Spec s;
    s.id = id;
    s.size_m = size_m;
    s.platform_T_tag = make_transform<Scalar>(Quat<Scalar>(q.coeffs() / n).toRotationMatrix(), Vec3<Scalar>(x, y, z));
    return add(s);
  }

  /// Adds a tag from an apriltag_ros bundle description (`id, size, x, y, z,
  /// qw, qx, qy, qz`: the tag's pose in the bundle frame). apriltag_ros' tag
  /// and bundle frames have x right, y up and z out of the tag toward the
  /// viewer; deckland's platform and tag frames have z into the deck. Each
  /// pair differs by a rotation of pi about x, which this applies on both
  /// sides: platform_T_tag = Rx(pi) * bundle_T_tag * Rx(pi).
  [[nodiscard]] Status add_from_apriltag_ros_bundle(int id, Scalar size_m, Scalar x, Scalar y, Scalar z, Scalar qw,
                                                    Scalar qx, Scalar qy, Scalar qz) noexcept {
    const Quat<Scalar> q(qw, qx, qy, qz);
    const Scalar n = q.norm();
    if (!std::isfinite(n) || n < Scalar(1e-6)) return Status::InvalidRotation;
    const Mat3<Scalar> Rx = Vec3<Scalar>(Scalar(1), Scalar(-1), Scalar(-1)).asDiagonal();
    const Mat3<Scalar> bundle_R_tag = Quat<Scalar>(q.coeffs() / n).toRotationMatrix();
    Spec s;
    s.id = id;
    s.size_m = size_m;
    s.platform_T_tag = make_transform<Scalar>(Rx * bundle_R_tag * Rx, Rx * Vec3<Scalar>(x, y, z));
    return add(s);
  }

  /// Status of construction from a list (Ok, or the first failure).
  [[nodiscard]] Status status() const noexcept { return status_; }
  /// Index in the constructor's list of the first tag that failed, or -1.
  [[nodiscard]] int error_index() const noexcept { return error_index_; }
  [[nodiscard]] std::size_t size() const noexcept { return tags_.size(); }
  [[nodiscard]] bool empty() const noexcept { return tags_.empty(); }
  [[nodiscard]] const Spec& operator[](std::size_t i) const noexcept { return tags_[i]; }
  /// The inverse of tag i's platform_T_tag (what Eq. 1 takes), computed once when the tag was added.
  [[nodiscard]] const Transform3<Scalar>& tag_T_platform(std::size_t i) const noexcept {
    DECKLAND_ASSERT(i < tags_.size());
    return tag_T_platform_[i];
  }
  [[nodiscard]] const Spec* begin() const noexcept { return tags_.begin(); }
  [[nodiscard]] const Spec* end() const noexcept { return tags_.end(); }
  /// Index of the tag with this id, or -1.
  [[nodiscard]] int index_of(int id) const noexcept {
    for (std::size_t i = 0; i < tags_.size(); ++i) {
      if (tags_[i].id == id) return static_cast<int>(i);
    }
    return -1;
  }
  /// The tag with this id, or nullptr.
  [[nodiscard]] const Spec* find(int id) const noexcept {
    const int i = index_of(id);
    return i < 0 ? nullptr : &tags_[static_cast<std::size_t>(i)];
  }
  /// Largest distance of any tag corner from the pad origin (m); 0 when empty.
  [[nodiscard]] Scalar radius_m() const noexcept {
    Scalar r = Scalar(0);
    for (const Spec& t : tags_) {
      for (int c = 0; c < 4; ++c) r = std::max(r, (t.platform_T_tag * tag_corner<Scalar>(c, t.size_m)).norm());
    }
    return r;
  }

 private:
  StaticVector<Spec, Capacity> tags_;
  std::array<Transform3<Scalar>, Capacity> tag_T_platform_{};  ///< [i]: inverse of tags_[i].platform_T_tag
  Status status_ = Status::Ok;
  int error_index_ = -1;
};

/// The 13-tag reference pad of DESIGN.md (the paper's Fig. 2): family
/// tag36h11, ids 1-13, 1.0 m x 1.0 m, every tag flat in the deck plane and
/// printed upright with the bow at the top of its bitmap.
///
///   id  size(m)  x bow(m)  y starboard(m)
///    1   0.03     0        0        centre
///    2-5 0.12    +-0.20 / 0 on the axes
///    6-9 0.05    +-0.08 on the diagonals
///  10-13 0.30    +-0.30 on the diagonals (the outer, big tags)
template <typename Scalar = double>
[[nodiscard]] inline PadLayout<Scalar> reference_pad() noexcept {
  struct Row {
    int id;
    double size, x, y;
  };
  constexpr Row rows[] = {
      {1, 0.03, 0.0, 0.0},     {2, 0.12, 0.20, 0.0},    {3, 0.12, 0.0, 0.20},    {4, 0.12, -0.20, 0.0},
      {5, 0.12, 0.0, -0.20},   {6, 0.05, 0.08, 0.08},   {7, 0.05, -0.08, 0.08},  {8, 0.05, -0.08, -0.08},
      {9, 0.05, 0.08, -0.08},  {10, 0.30, 0.30, 0.30},  {11, 0.30, 0.30, -0.30}, {12, 0.30, -0.30, -0.30},
      {13, 0.30, -0.30, 0.30},
  };
  PadLayout<Scalar> pad;
  for (const Row& r : rows) {
    TagSpec<Scalar> t;
    t.id = r.id;
    t.size_m = Scalar(r.size);
    t.platform_T_tag = make_transform<Scalar>(platform_R_tag_flat<Scalar>(), Vec3<Scalar>(Scalar(r.x), Scalar(r.y), 0));
    const Status s = pad.add(t);
    DECKLAND_ASSERT(s == Status::Ok);
    static_cast<void>(s);
  }
  return pad;
}

}  // namespace deckland
