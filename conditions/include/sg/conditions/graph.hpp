// The graph a condition is checked against (docs/CONDITIONS.md "The graph"):
// its objects, numbered densely, with their types, and its triplets, indexed
// so that a ground atom is one lookup and a join walks adjacency lists —
//   - a triplet (s, r, o) is found in an open-addressing hash of (r, s, o),
//     or, when s == o (an attribute), in a per-relation flag per object;
//   - per relation, the list of its triplets, and per (relation, subject) and
//     (relation, object) the lists of the triplets from and to the object,
//     with their lengths (what the evaluator orders its joins by);
//   - per type, the list of the live objects of the type.
// Object ids are looked up by name at the edges (parsing, binding) in a
// sorted index, never in an evaluation.
//
// Capacity: a graph grows as it is filled until reserve(objects, triplets)
// fixes its capacity. After that nothing it does allocates: an object or a
// triplet beyond the capacity is refused and counted (refused()), never
// allocated. The service keeps one reserved graph, numbered as its
// SceneState's slots, and brings it up to date each cycle with
// sync_objects(state) then apply(result.added, result.removed).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "sg/cell_model.hpp"
#include "sg/pose.hpp"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"

namespace sg::cond {

class Evaluator;

class Graph {
 public:
  static constexpr std::uint32_t kNone = UINT32_MAX;

  explicit Graph(const CellModel& model);
  // The graph of a scene as it stands (its live objects and triplets),
  // numbered as the state's slots: object o is ObjectIndex(o), so that the
  // changes step() reports apply to it as they are. Not real-time.
  static Graph of(const SceneState& state);

  // Capacity for `objects` object numbers (slots) and `triplets` triplets,
  // allocated now; from here on the graph allocates nothing and refuses
  // (and counts) what does not fit. Not real-time. Objects at most 2^24.
  void reserve(std::size_t objects, std::size_t triplets);

  // An object, given the lowest free number (its number; nullopt if the id
  // is taken, longer than kMaxIdLength, or the graph is full).
  std::optional<std::uint32_t> add_object(std::string_view id, TypeId type);
  // The object and every triplet about it. False if it was not live.
  bool remove_object(std::uint32_t object) noexcept;
  // A triplet; its objects must have been added (else it is ignored: false).
  bool add(std::string_view subject, RelationId relation, std::string_view object);
  // The same by number. True if the triplet is in the graph after it (it
  // was added, or was there); false if an object is not live or it did not
  // fit (refused()).
  bool insert(std::uint32_t subject, RelationId relation, std::uint32_t object);
  // True if the triplet was there.
  bool remove(std::uint32_t subject, RelationId relation, std::uint32_t object) noexcept;

  // REAL-TIME within capacity (reserve): brings the objects in line with
  // the state (numbered as its slots): objects that came are added, objects
  // that left are removed with their triplets. True if any came or left.
  bool sync_objects(const SceneState& state);
  // REAL-TIME within capacity: a cycle's net changes (StepResult::added,
  // ::removed), numbered as the state's slots; call sync_objects first, so
  // that the objects that came are in the graph.
  void apply(std::span<const Triplet> added, std::span<const Triplet> removed);

  [[nodiscard]] const CellModel& model() const noexcept { return *model_; }
  // Live objects.
  [[nodiscard]] std::size_t object_count() const noexcept { return live_list_.size(); }
  // Every live object's number is below it.
  [[nodiscard]] std::uint32_t slot_count() const noexcept { return slot_count_; }
  [[nodiscard]] bool live(std::uint32_t object) const noexcept { return object < slot_count_ && live_[object] != 0; }
  [[nodiscard]] std::string_view id(std::uint32_t object) const noexcept;
  [[nodiscard]] TypeId type(std::uint32_t object) const noexcept { return types_[object]; }
  // The live objects, and those of one type, in no particular order.
  [[nodiscard]] std::span<const std::uint32_t> objects() const noexcept { return live_list_; }
  [[nodiscard]] std::span<const std::uint32_t> objects_of(TypeId type) const noexcept;
  // By id, O(log n), no allocation.
  [[nodiscard]] std::optional<std::uint32_t> find(std::string_view id) const noexcept;
  [[nodiscard]] bool holds(RelationId r, std::uint32_t subject, std::uint32_t object) const noexcept;
  // Whether any triplet of `r` matches, an unset side matching any object.
  [[nodiscard]] bool any(RelationId r, std::optional<std::uint32_t> subject,
                         std::optional<std::uint32_t> object) const noexcept;
  // How many triplets of r there are; from `subject`; to `object`.
  [[nodiscard]] std::uint32_t count(RelationId r) const noexcept {
    return r.value() < relations_ ? rel_count_[r.value()] : 0;
  }
  [[nodiscard]] std::uint32_t count_from(RelationId r, std::uint32_t subject) const noexcept;
  [[nodiscard]] std::uint32_t count_to(RelationId r, std::uint32_t object) const noexcept;
  [[nodiscard]] std::size_t triplet_count() const noexcept { return triplets_; }

  [[nodiscard]] std::size_t object_capacity() const noexcept { return objects_cap_; }
  [[nodiscard]] std::size_t triplet_capacity() const noexcept { return facts_.size(); }
  // Objects and triplets refused since construction because the reserved
  // capacity was full.
  [[nodiscard]] std::uint64_t refused() const noexcept { return refused_; }
  // Changes whenever objects come or go (unique across graphs): what a
  // compiled condition resolves its ids against.
  [[nodiscard]] std::uint64_t objects_version() const noexcept { return version_; }

 private:
  friend class Evaluator;

  struct Fact {
    std::uint32_t subject = kNone, object = kNone;
    std::uint32_t rel_next = kNone, rel_prev = kNone;  // free facts: rel_next is the free list
    std::uint32_t out_next = kNone, out_prev = kNone;
    std::uint32_t in_next = kNone, in_prev = kNone;
    RelationId relation;
  };

  void allocate(std::size_t objects, std::size_t triplets);
  void grow(std::size_t objects, std::size_t triplets);
  bool add_at(std::uint32_t slot, std::string_view id, TypeId type);
  [[nodiscard]] std::size_t cell(RelationId r, std::uint32_t object) const noexcept {
    return std::size_t{r.value()} * objects_cap_ + object;
  }
  [[nodiscard]] std::uint32_t find_fact(RelationId r, std::uint32_t s, std::uint32_t o) const noexcept;
  [[nodiscard]] std::size_t home(RelationId r, std::uint32_t s, std::uint32_t o) const noexcept;
  void erase_fact(std::uint32_t f) noexcept;
  [[nodiscard]] int compare_id(std::uint32_t object, std::string_view id) const noexcept;
  void bump() noexcept;

  const CellModel* model_;
  std::size_t relations_ = 0;
  std::size_t objects_cap_ = 0;
  bool fixed_ = false;
  std::uint64_t refused_ = 0;
  std::uint64_t version_ = 0;
  std::uint32_t slot_count_ = 0;
  std::size_t triplets_ = 0;
  // Objects, by number.
  std::vector<std::array<char, kMaxIdLength + 1>> ids_;
  std::vector<std::uint8_t> id_length_;
  std::vector<TypeId> types_;
  std::vector<std::uint8_t> live_;
  std::vector<std::uint64_t> appearance_;  // ObjectSlot::appearance of a synced object (0: added by id)
  std::vector<std::uint32_t> live_list_, live_at_;  // live objects; an object's place in it
  std::vector<std::vector<std::uint32_t>> type_lists_;
  std::vector<std::uint32_t> type_at_;
  std::vector<std::uint32_t> by_name_;  // live objects sorted by id
  // Triplets.
  std::vector<Fact> facts_;
  std::uint32_t free_fact_ = kNone;
  std::vector<std::uint32_t> rel_head_, rel_count_;
  std::vector<std::uint32_t> out_head_, out_count_, in_head_, in_count_;  // [relation * objects_cap_ + object]
  std::vector<std::uint8_t> self_;                                        // (o, r, o) holds
  std::vector<std::uint32_t> table_;                                      // hash of (r, s, o) -> fact
  std::size_t table_mask_ = 0;
};

}  // namespace sg::cond
