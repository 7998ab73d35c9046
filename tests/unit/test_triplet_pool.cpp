#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>

#include "sg/triplet_pool.hpp"

namespace sg {
namespace {

using Key = std::tuple<std::uint32_t, std::uint16_t, std::uint32_t>;

std::set<Key> subject_list(const TripletPool& pool, ObjectIndex x) {
  std::set<Key> out;
  for (TripletSlot t = pool.first_as_subject(x); t.valid(); t = pool.next_as_subject(t)) {
    out.insert({pool.subject(t).value(), pool.relation(t).value(), pool.object(t).value()});
  }
  return out;
}

std::set<Key> object_list(const TripletPool& pool, ObjectIndex x) {
  std::set<Key> out;
  for (TripletSlot t = pool.first_as_object(x); t.valid(); t = pool.next_as_object(t)) {
    out.insert({pool.subject(t).value(), pool.relation(t).value(), pool.object(t).value()});
  }
  return out;
}

TEST(TripletPool, InsertFindErase) {
  TripletPool sut(8, 4);
  const ObjectIndex a(0), b(1);
  const RelationId on(3), upright(1);
  EXPECT_FALSE(sut.contains(a, on, b));
  const TripletSlot t = sut.insert(a, on, b);
  ASSERT_TRUE(t.valid());
  EXPECT_TRUE(sut.contains(a, on, b));
  EXPECT_FALSE(sut.contains(b, on, a)) << "order matters: (a, on, b) is not (b, on, a)";
  EXPECT_FALSE(sut.contains(a, upright, b));
  sut.insert(a, upright, a);
  EXPECT_EQ(sut.size(), 2u);
  EXPECT_TRUE(sut.descriptive(sut.find(a, upright, a)));
  EXPECT_FALSE(sut.descriptive(t));
  sut.erase(t);
  EXPECT_FALSE(sut.contains(a, on, b));
  EXPECT_TRUE(sut.contains(a, upright, a));
  EXPECT_EQ(sut.size(), 1u);
}

TEST(TripletPool, FullMeansNoNeverGrowth) {
  TripletPool sut(3, 2);
  EXPECT_TRUE(sut.insert(ObjectIndex(0), RelationId(0), ObjectIndex(0)).valid());
  EXPECT_TRUE(sut.insert(ObjectIndex(0), RelationId(1), ObjectIndex(0)).valid());
  EXPECT_TRUE(sut.insert(ObjectIndex(0), RelationId(2), ObjectIndex(1)).valid());
  EXPECT_FALSE(sut.insert(ObjectIndex(1), RelationId(0), ObjectIndex(1)).valid());
  EXPECT_EQ(sut.size(), 3u);
  EXPECT_EQ(sut.capacity(), 3u);
  sut.erase(sut.find(ObjectIndex(0), RelationId(1), ObjectIndex(0)));
  EXPECT_TRUE(sut.insert(ObjectIndex(1), RelationId(0), ObjectIndex(1)).valid()) << "a freed slot is reused";
}

TEST(TripletPool, PerObjectListsTrackEveryInsertAndErase) {
  TripletPool sut(64, 3);
  const ObjectIndex a(0), b(1), c(2);
  sut.insert(a, RelationId(0), a);
  sut.insert(a, RelationId(5), b);
  sut.insert(c, RelationId(5), b);
  sut.insert(b, RelationId(6), c);
  EXPECT_EQ(subject_list(sut, a), (std::set<Key>{{0, 0, 0}, {0, 5, 1}}));
  EXPECT_EQ(object_list(sut, b), (std::set<Key>{{0, 5, 1}, {2, 5, 1}}));
  EXPECT_EQ(object_list(sut, a), (std::set<Key>{})) << "descriptive triplets are in the subject list only";
  sut.erase(sut.find(a, RelationId(5), b));
  EXPECT_EQ(subject_list(sut, a), (std::set<Key>{{0, 0, 0}}));
  EXPECT_EQ(object_list(sut, b), (std::set<Key>{{2, 5, 1}}));
}

// Against a std::set model under random churn: presence, size and lists agree.
TEST(TripletPool, AgreesWithAReferenceUnderRandomChurn) {
  constexpr std::uint32_t kObjects = 20;
  TripletPool sut(200, kObjects);
  std::set<Key> reference;
  std::mt19937 rng(7);
  for (int step = 0; step < 20000; ++step) {
    const Key k{rng() % kObjects, static_cast<std::uint16_t>(rng() % 4), rng() % kObjects};
    const ObjectIndex s(std::get<0>(k)), o(std::get<2>(k));
    const RelationId r(std::get<1>(k));
    const TripletSlot found = sut.find(s, r, o);
    ASSERT_EQ(found.valid(), reference.count(k) == 1);
    if (found.valid()) {
      sut.erase(found);
      reference.erase(k);
    } else if (reference.size() < 200) {
      ASSERT_TRUE(sut.insert(s, r, o).valid());
      reference.insert(k);
    }
    ASSERT_EQ(sut.size(), reference.size());
  }
  for (std::uint32_t x = 0; x < kObjects; ++x) {
    std::set<Key> as_subject, as_object;
    for (const Key& k : reference) {
      if (std::get<0>(k) == x) as_subject.insert(k);
      if (std::get<2>(k) == x && std::get<0>(k) != x) as_object.insert(k);
    }
    EXPECT_EQ(subject_list(sut, ObjectIndex(x)), as_subject);
    EXPECT_EQ(object_list(sut, ObjectIndex(x)), as_object);
  }
}

}  // namespace
}  // namespace sg
