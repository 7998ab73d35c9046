// Typed indices (Drake's Identifier<Tag> idea): an object index is not a
// relation id is not a triplet slot, and the compiler says so.
#pragma once

#include <compare>
#include <cstdint>
#include <limits>

namespace sg {

template <typename Tag, typename Rep = std::uint32_t>
class Index {
 public:
  using rep = Rep;
  static constexpr Rep kInvalid = std::numeric_limits<Rep>::max();

  constexpr Index() noexcept = default;
  constexpr explicit Index(Rep v) noexcept : v_(v) {}
  [[nodiscard]] constexpr Rep value() const noexcept { return v_; }
  [[nodiscard]] constexpr bool valid() const noexcept { return v_ != kInvalid; }
  constexpr auto operator<=>(const Index&) const noexcept = default;

 private:
  Rep v_ = kInvalid;
};

using ObjectIndex = Index<struct ObjectTag>;
using TypeId = Index<struct TypeTag, std::uint16_t>;
using RelationId = Index<struct RelationTag, std::uint16_t>;
using TripletSlot = Index<struct TripletTag>;

}  // namespace sg
