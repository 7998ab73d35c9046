// The update cycle (thesis algorithms 2.1-2.6, docs/SEMANTICS.md "Update
// cycle"). REAL-TIME: every function in this file runs on the cycle thread.
// No allocation (all buffers are sized by SceneData's constructor), no
// lock, no system call, no exception.

#include "sg/step.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "engine/pose_filter.hpp"
#include "engine/scene_data.hpp"
#include "sg/sample_check.hpp"

namespace sg {

std::uint32_t StepStats::rejected_total() const noexcept {
  return std::accumulate(rejected.begin(), rejected.end(), 0u);
}

namespace {

// One cycle of the engine over a state's data. The mode is a template
// parameter: the benchmark-only naive mode (sg-perf) is chosen once, in
// step(), and compiled out of the product's path.
template <EvaluationMode Mode>
struct StepEngine {
  static constexpr bool kNaive = Mode == EvaluationMode::kNaive;

  // A new cycle of `state`.
  explicit StepEngine(engine::SceneData& state) noexcept : model(state.model), s(state), cycle(++state.cycle) {}

  const CellModel& model;
  engine::SceneData& s;
  StepResult result;
  std::uint64_t cycle;

  // --- bookkeeping ----------------------------------------------------------

  [[nodiscard]] bool changed(ObjectIndex x) const noexcept { return s.objects[x.value()].changed_cycle == cycle; }
  // A new object's triplets are decided only from its entry cycle on, a
  // cell's longest dwell after it appeared (docs/SEMANTICS.md "Dwell").
  [[nodiscard]] bool entered(ObjectIndex x) const noexcept { return s.objects[x.value()].enters_cycle <= cycle; }
  [[nodiscard]] bool enters_now(ObjectIndex x) const noexcept { return s.objects[x.value()].enters_cycle == cycle; }

  void mark_dirty(ObjectIndex x) noexcept {
    ObjectSlot& o = s.objects[x.value()];
    if (o.dirty_cycle == cycle) return;
    o.dirty_cycle = cycle;
    if (s.dirty.size() < s.dirty.capacity()) s.dirty.push_back(x);
  }

  // Net changes: a triplet removed and added back in one cycle (or the other
  // way round) is no change.
  static bool cancel(std::vector<Triplet>& list, const Triplet& t) noexcept {
    const auto it = std::find(list.begin(), list.end(), t);
    if (it == list.end()) return false;
    list.erase(it);  // shifts in place: no allocation
    return true;
  }

  void record(std::vector<Triplet>& into, std::vector<Triplet>& opposite, const Triplet& t) noexcept {
    if (cancel(opposite, t)) return;
    if (into.size() < into.capacity()) {
      into.push_back(t);
    } else {
      ++result.stats.change_overflow;
    }
  }

  void remove(TripletSlot slot) noexcept {
    const Triplet t{s.pool.subject(slot), s.pool.relation(slot), s.pool.object(slot)};
    s.pool.erase(slot);
    if (s.pending->size() != 0) s.pending->erase(t);  // it waited to go: gone
    record(s.removed, s.added, t);
    if (t.subject != t.object) {
      mark_dirty(t.subject);
      mark_dirty(t.object);
    }
  }

  void add(ObjectIndex subject, RelationId relation, ObjectIndex object) noexcept {
    if (subject == object) {
      // Exclusive attributes never co-exist: the one that now passes its
      // strict create test displaces the others.
      const std::uint64_t exclusive = model.exclusive_with(relation);
      if (exclusive != 0) {
        TripletSlot t = s.pool.first_as_subject(subject);
        while (t.valid()) {
          const TripletSlot next = s.pool.next_as_subject(t);
          if (s.pool.descriptive(t) && (exclusive >> s.pool.relation(t).value() & 1u)) remove(t);
          t = next;
        }
      }
    }
    const TripletSlot slot = s.pool.insert(subject, relation, object);
    if (!slot.valid()) {
      ++result.stats.pool_full;
      return;
    }
    record(s.added, s.removed, Triplet{subject, relation, object});
    if (s.pending->size() != 0) s.pending->erase(Triplet{subject, relation, object});  // it waited to come
    if (subject != object) {
      mark_dirty(subject);
      mark_dirty(object);
    }
  }

  // SG_HOLDS, SG_DOES_NOT_HOLD, or a negative status (counted).
  int32_t evaluate(RelationId r, sg_mode mode, ObjectIndex a, const ObjectIndex* b) noexcept {
    const Relation& rel = model.relation(r);
    const LoadedPlugin& plugin = model.plugins()[rel.plugin];
    ++result.stats.evaluations;
    const int32_t v = plugin.descriptor().evaluate(plugin.instance(), rel.plugin_relation, mode,
                                                   &s.objects[a.value()].view,
                                                   b != nullptr ? &s.objects[b->value()].view : nullptr, &s.host);
    if (v < 0 && result.stats.plugin_errors++ == 0) {
      result.stats.first_plugin_error = PluginErrorAt{r, a, b != nullptr ? *b : a, v};
    }
    return v;
  }

  // --- dwell (docs/SEMANTICS.md "Dwell") ------------------------------------
  // A test that decides a change starts (or continues) a run; a test that
  // does not ends it. The change is made when the run has lasted the
  // relation's dwell (settle()), or at once for a relation without one.

  // t is absent and its create test passed this cycle.
  void create_passed(const Triplet& t) noexcept {
    // An object entering now brings what holds of it at once: it has waited
    // its dwell already.
    if (s.dwell_cycles[t.relation.value()] == 0 || enters_now(t.subject) || enters_now(t.object)) {
      add(t.subject, t.relation, t.object);
      return;
    }
    Pending* p = s.pending->find(t);
    if (p == nullptr) p = s.pending->insert(t, false, cycle);
    if (p == nullptr) {  // no room to wait: change now, counted
      ++result.stats.pending_full;
      add(t.subject, t.relation, t.object);
      return;
    }
    p->checked = cycle;
  }

  // t is absent and its create test did not pass: a run waiting to add it ends.
  void create_failed(const Triplet& t) noexcept {
    if (s.pending->size() != 0) s.pending->erase(t);
  }

  // The triplet at `slot` failed its destroy test this cycle.
  void destroy_failed(TripletSlot slot) noexcept {
    const Triplet t{s.pool.subject(slot), s.pool.relation(slot), s.pool.object(slot)};
    if (s.dwell_cycles[t.relation.value()] == 0) {
      remove(slot);
      return;
    }
    Pending* p = s.pending->find(t);
    if (p == nullptr) p = s.pending->insert(t, true, cycle);
    if (p == nullptr) {
      ++result.stats.pending_full;
      remove(slot);
      return;
    }
    p->checked = cycle;
  }

  // The triplet at `slot` passed its destroy test: a run waiting to remove it ends.
  void destroy_held(TripletSlot slot) noexcept {
    if (s.pending->size() != 0) s.pending->erase(Triplet{s.pool.subject(slot), s.pool.relation(slot), s.pool.object(slot)});
  }

  // Whether a present relational triplet fails its destroy test: its members
  // out of each other's reach in the broadphase, or the plugin says so.
  bool relational_destroy_fails(RelationId r, ObjectIndex a, ObjectIndex b) noexcept {
    return (!kNaive && !s.geometry->near(a, b)) || evaluate(r, SG_MODE_DESTROY, a, &b) == SG_DOES_NOT_HOLD;
  }

  // Every pending triplet not evaluated this cycle (its objects did not
  // move) is evaluated now, so a run counts every cycle; the runs that have
  // lasted their dwell make their change.
  void settle() noexcept {
    PendingSet& pending = *s.pending;
    if (pending.size() == 0) return;
    // Backwards: erase_at(i) moves the last entry, already seen, into i.
    for (std::uint32_t i = pending.size(); i-- > 0;) {
      Pending& p = pending.at(i);
      if (p.checked != cycle) {
        const Triplet t = p.triplet;
        const bool relational = t.subject != t.object;
        bool goes_on = false;
        if (p.destroy) {
          goes_on = relational ? relational_destroy_fails(t.relation, t.subject, t.object)
                               : evaluate(t.relation, SG_MODE_DESTROY, t.subject, nullptr) == SG_DOES_NOT_HOLD;
        } else {
          goes_on = evaluate(t.relation, SG_MODE_CREATE, t.subject, relational ? &t.object : nullptr) == SG_HOLDS;
        }
        if (!goes_on) {
          pending.erase_at(i);
          continue;
        }
        pending.at(i).checked = cycle;
      }
      const Pending& q = pending.at(i);
      if (cycle - q.since >= s.dwell_cycles[q.triplet.relation.value()]) s.due.push_back(q);  // capacity: the set's
    }
    // The changes, in the order the runs began (oldest first), so that the
    // outcome does not depend on where the set's entries happen to lie.
    std::sort(s.due.begin(), s.due.end(), [](const Pending& a, const Pending& b) {
      if (a.since != b.since) return a.since < b.since;
      if (a.triplet.subject != b.triplet.subject) return a.triplet.subject < b.triplet.subject;
      if (a.triplet.relation != b.triplet.relation) return a.triplet.relation < b.triplet.relation;
      return a.triplet.object < b.triplet.object;
    });
    for (const Pending& d : s.due) {
      const Triplet& t = d.triplet;
      if (pending.find(t) == nullptr) continue;  // an earlier change took it (an exclusive attribute displaced)
      if (d.destroy) {
        const TripletSlot slot = s.pool.find(t.subject, t.relation, t.object);
        if (slot.valid()) {
          remove(slot);
        } else {
          pending.erase(t);
        }
      } else if (!s.pool.contains(t.subject, t.relation, t.object)) {
        add(t.subject, t.relation, t.object);
        pending.erase(t);  // add() erased it unless the pool was full
      } else {
        pending.erase(t);
      }
    }
    s.due.clear();
  }

  // --- phase 0: objects that leave (docs/SEMANTICS.md "Objects that leave") -

  // Its triplets go (its neighbours' derived attributes follow: remove()
  // marks them dirty), its geometry leaves the broadphase, its slot is free
  // from the next cycle on.
  void leave(const PoseFrame& frame) noexcept {
    for (const std::string_view id : frame.removed) {
      const std::optional<ObjectIndex> index = s.find_object(id);
      if (!index) {
        ++result.stats.removals_unknown;
        continue;
      }
      TripletSlot t = s.pool.first_as_subject(*index);
      while (t.valid()) {
        const TripletSlot next = s.pool.next_as_subject(t);
        remove(t);
        t = next;
      }
      t = s.pool.first_as_object(*index);
      while (t.valid()) {
        const TripletSlot next = s.pool.next_as_object(t);
        remove(t);
        t = next;
      }
      // Runs waiting to add a triplet of it end with it (those waiting to
      // remove one went with the triplet).
      for (std::uint32_t i = s.pending->size(); i-- > 0;) {
        const Triplet& p = s.pending->at(i).triplet;
        if (p.subject == *index || p.object == *index) s.pending->erase_at(i);
      }
      s.geometry->remove(*index);
      s.release_object(*index);
      ++result.stats.objects_removed;
    }
  }

  // The object's pose for this cycle: counted as changed past the change
  // thresholds (or when `force`d), then placed.
  void move(ObjectIndex index, const Eigen::Vector3d& p_new, const Eigen::Quaterniond& q_new, std::int32_t closed,
            bool force) noexcept {
    const CellConfig& config = model.config();
    ObjectSlot& o = s.objects[index.value()];
    bool is_changed = force;
    if (!is_changed) {
      const Eigen::Vector3d p_old(o.view.position[0], o.view.position[1], o.view.position[2]);
      const Eigen::Quaterniond q_old(o.orientation[3], o.orientation[0], o.orientation[1], o.orientation[2]);
      // The angle of R_old^T R_new, from the relative quaternion.
      const Eigen::Quaterniond rel = q_old.conjugate() * q_new;
      const double angle = 2.0 * std::atan2(rel.vec().norm(), std::abs(rel.w()));
      is_changed = (p_new - p_old).norm() > config.change_distance_m || angle > config.change_angle_rad;
    }
    is_changed = is_changed || closed != o.view.closed;
    if (!is_changed || o.changed_cycle == cycle) return;

    o.view.closed = closed;
    for (int k = 0; k < 3; ++k) o.view.position[k] = p_new[k];
    const Eigen::Matrix3d R = q_new.toRotationMatrix();
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) o.view.rotation[row * 3 + col] = R(row, col);
    }
    o.orientation = {q_new.x(), q_new.y(), q_new.z(), q_new.w()};
    o.changed_cycle = cycle;
    s.changed.push_back(index);  // capacity = max objects, each at most once a cycle
    mark_dirty(index);
    s.geometry->place(index, o.type, o.view);
  }

  // A sample the gate held back, and no sample of that object for the
  // cell's longest dwell (at least a cycle) since: nothing contradicts it,
  // the jump is taken (a source that sends only what changed sends a move
  // once). Waiting the dwell keeps an outlier followed by a dropout or two
  // from being taken for a move.
  void confirm_held() noexcept {
    const std::uint64_t wait = std::max<std::uint32_t>(1, s.entry_cycles);
    for (std::size_t i = s.held.size(); i-- > 0;) {
      const ObjectIndex x = s.held[i];
      ObjectSlot& o = s.objects[x.value()];
      if (o.live && o.filter.holding_back && cycle - o.filter.held_cycle >= wait) {
        Eigen::Vector3d p(o.filter.held_position[0], o.filter.held_position[1], o.filter.held_position[2]);
        Eigen::Quaterniond q(o.filter.held_orientation[3], o.filter.held_orientation[0], o.filter.held_orientation[1],
                             o.filter.held_orientation[2]);
        restart_filter(o.filter, p, q, cycle);
        move(x, p, q, o.view.closed, false);
      } else if (o.live && o.filter.holding_back) {
        continue;  // still waiting
      }
      s.held[i] = s.held.back();
      s.held.pop_back();
    }
  }

  // --- phase 1: newest pose per object, change detection (thesis alg. 2.2) -

  void ingest(const PoseFrame& frame) noexcept {
    const CellConfig& config = model.config();
    for (const PoseSample& sample : frame.samples) {
      std::optional<ObjectIndex> index = s.find_object(sample.id);
      const bool full = s.free_slots.empty() && s.slot_count == s.objects.size();
      TypeId new_type;
      SampleError error = check_sample(model, sample, index ? std::string_view(s.objects[index->value()].view.type) : "",
                                       full, &new_type);
      bool appeared = false;
      if (error == SampleError::kOk && index && s.objects[index->value()].seen_cycle == cycle) {
        error = SampleError::kDuplicateId;
      } else if (error == SampleError::kOk && !index) {
        const ObjectIndex fresh = s.insert_object(sample.id, new_type);
        index = fresh;
        appeared = true;
        s.objects[fresh.value()].enters_cycle = cycle + s.entry_cycles;
        if (s.entry_cycles > 0) s.entering.push_back(fresh);  // capacity: max objects, each once
      }
      if (error != SampleError::kOk) {
        ++result.stats.rejected[static_cast<std::size_t>(error)];
        continue;
      }
      ObjectSlot& o = s.objects[index->value()];
      o.seen_cycle = cycle;

      const auto& q = sample.orientation;
      Eigen::Quaterniond q_new = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
      Eigen::Vector3d p_new(sample.position[0], sample.position[1], sample.position[2]);
      const bool was_holding_back = o.filter.holding_back;
      if (model.filtered(o.type)) {
        const ObjectType& type = model.type(o.type);
        if (filter_pose(o.filter, config.filter, type.noise_position_m, type.noise_rotation_rad, cycle,
                        static_cast<double>(s.period_ns) * 1e-9, p_new, q_new) == FilterResult::kHeldBack) {
          // An outlier, or the first sample of a jump: the object keeps the
          // pose it was evaluated at (its gripper flag still counts).
          ++result.stats.outliers_held;
          p_new = Eigen::Vector3d(o.view.position[0], o.view.position[1], o.view.position[2]);
          q_new = Eigen::Quaterniond(o.orientation[3], o.orientation[0], o.orientation[1], o.orientation[2]);
        }
      }
      const std::int32_t closed = o.view.is_gripper && sample.closed >= 0 ? sample.closed : o.view.closed;
      move(*index, p_new, q_new, closed, appeared || kNaive);
      if (o.filter.holding_back && !was_holding_back) s.held.push_back(*index);  // capacity: max objects, each once
    }
    confirm_held();
    if constexpr (kNaive) {
      // No change detection: every object is evaluated again, moved or not.
      for (std::uint32_t i = 0; i < s.slot_count; ++i) {
        ObjectSlot& o = s.objects[i];
        if (!o.live || o.changed_cycle == cycle) continue;
        o.changed_cycle = cycle;
        s.changed.push_back(ObjectIndex(i));
        mark_dirty(ObjectIndex(i));
        s.geometry->place(ObjectIndex(i), o.type, o.view);
      }
    }
    s.geometry->commit();
    result.stats.changed_objects = static_cast<std::uint32_t>(s.changed.size());
  }

  // New objects whose entry cycle is now are evaluated as if they moved.
  void admit() noexcept {
    for (std::size_t i = s.entering.size(); i-- > 0;) {
      const ObjectIndex x = s.entering[i];
      ObjectSlot& o = s.objects[x.value()];
      if (o.live && o.enters_cycle > cycle) continue;
      if (o.live && o.changed_cycle != cycle) {
        o.changed_cycle = cycle;
        s.changed.push_back(x);  // capacity = max objects, each at most once a cycle
        mark_dirty(x);
      }
      s.entering[i] = s.entering.back();
      s.entering.pop_back();
    }
  }

  // --- phase 2: prune under destroy thresholds (thesis alg. 2.4) ------------

  void prune_relational(TripletSlot t) noexcept {
    if (s.pool.stamp(t) == cycle) return;  // both members changed: checked once
    s.pool.set_stamp(t, cycle);
    const ObjectIndex a = s.pool.subject(t), b = s.pool.object(t);
    if (relational_destroy_fails(s.pool.relation(t), a, b)) {
      destroy_failed(t);
    } else {
      destroy_held(t);
    }
  }

  void prune() noexcept {
    for (const ObjectIndex x : s.changed) {
      TripletSlot t = s.pool.first_as_subject(x);
      while (t.valid()) {
        const TripletSlot next = s.pool.next_as_subject(t);
        const RelationId r = s.pool.relation(t);
        if (s.pool.descriptive(t)) {
          if (model.relation(r).kind == SG_KIND_ATTRIBUTE) {
            if (evaluate(r, SG_MODE_DESTROY, x, nullptr) == SG_DOES_NOT_HOLD) {
              destroy_failed(t);
            } else {
              destroy_held(t);
            }
          }
        } else {
          prune_relational(t);
        }
        t = next;
      }
      t = s.pool.first_as_object(x);
      while (t.valid()) {
        const TripletSlot next = s.pool.next_as_object(t);
        prune_relational(t);
        t = next;
      }
    }
  }

  // --- phase 3: create under create thresholds (thesis alg. 2.5, 2.6) -------

  void create_attributes() noexcept {
    for (const ObjectIndex x : s.changed) {
      if (!entered(x)) continue;
      for (const RelationId a : model.attributes_of(s.objects[x.value()].type)) {
        if (s.pool.contains(x, a, x)) continue;
        if (evaluate(a, SG_MODE_CREATE, x, nullptr) == SG_HOLDS) {
          create_passed(Triplet{x, a, x});
        } else {
          create_failed(Triplet{x, a, x});
        }
      }
    }
  }

  void create_pair(ObjectIndex a, ObjectIndex b) noexcept {
    if (!entered(a) || !entered(b)) return;
    for (const RelationId p : model.predicates_of(s.objects[a.value()].type, s.objects[b.value()].type)) {
      if (s.pool.contains(a, p, b)) continue;
      if (evaluate(p, SG_MODE_CREATE, a, &b) == SG_HOLDS) {
        create_passed(Triplet{a, p, b});
      } else {
        create_failed(Triplet{a, p, b});
      }
    }
  }

  void create_relations() noexcept {
    if constexpr (kNaive) {  // every pair, no broadphase
      for (std::uint32_t i = 0; i < s.slot_count; ++i) {
        if (!s.objects[i].live) continue;
        for (std::uint32_t j = i + 1; j < s.slot_count; ++j) {
          if (!s.objects[j].live) continue;
          ++result.stats.candidate_pairs;
          create_pair(ObjectIndex(i), ObjectIndex(j));
          create_pair(ObjectIndex(j), ObjectIndex(i));
        }
      }
      return;
    }
    for (const ObjectIndex x : s.changed) {
      const std::uint32_t n =
          s.geometry->near_objects(x, s.near.data(), static_cast<std::uint32_t>(s.near.size()));
      for (std::uint32_t i = 0; i < n; ++i) {
        const ObjectIndex y = s.near[i];
        if (changed(y) && y < x) continue;  // the pair was done from y
        ++result.stats.candidate_pairs;
        create_pair(x, y);
        create_pair(y, x);
      }
    }
  }

  // --- phase 4: derived attributes, wherever the relations under them moved -

  void derive() noexcept {
    for (std::size_t i = 0; i < s.dirty.size(); ++i) {
      const ObjectIndex x = s.dirty[i];
      if (!s.objects[x.value()].live || !entered(x)) continue;  // it left this cycle, or has not entered
      for (const RelationId d : model.derived_of(s.objects[x.value()].type)) {
        const int32_t v = evaluate(d, SG_MODE_CREATE, x, nullptr);
        if (v < 0) continue;
        const TripletSlot present = s.pool.find(x, d, x);
        if (v == SG_HOLDS && !present.valid()) {
          add(x, d, x);
        } else if (v == SG_DOES_NOT_HOLD && present.valid()) {
          remove(present);
        }
      }
    }
  }

  static StepResult step(engine::SceneData& state, const PoseFrame& frame) noexcept {
    StepEngine engine(state);
    engine.run(frame);
    return engine.result;
  }

  void run(const PoseFrame& frame) noexcept {
    s.changed.clear();
    s.dirty.clear();
    s.added.clear();
    s.removed.clear();
    s.recycle_released();
    result.cycle = cycle;
    result.stats.samples = static_cast<std::uint32_t>(frame.samples.size());
    leave(frame);
    ingest(frame);
    if (!s.entering.empty()) admit();
    if (!s.changed.empty()) {
      prune();
      create_attributes();
      create_relations();
    }
    settle();  // the dwells, moved or not
    derive();  // also after removals alone: the neighbours of what left
    result.added = s.added;
    result.removed = s.removed;
    result.changed = !s.added.empty() || !s.removed.empty();
    result.stats.pending = s.pending->size();
  }
};

}  // namespace

std::string plugin_error_text(const CellModel& model, const PluginErrorAt& at, std::string_view subject_id,
                              std::string_view object_id) {
  const Relation& rel = model.relation(at.relation);
  const char* plugin = model.plugins()[rel.plugin].descriptor().name;
  const char* status = at.status == SG_ERR_PARAM   ? " (SG_ERR_PARAM)"
                       : at.status == SG_ERR_NOMEM ? " (SG_ERR_NOMEM)"
                       : at.status == SG_ERR_STATE ? " (SG_ERR_STATE)"
                                                   : "";
  std::string on = rel.kind == SG_KIND_PREDICATE ? "(" + std::string(subject_id) + ", " + std::string(object_id) + ")"
                                                 : std::string(subject_id);
  return "plugin '" + std::string(plugin) + "' (relation '" + rel.name + "') on " + on + ": evaluate returned " +
         std::to_string(at.status) + status;
}

StepResult step(SceneState& state, const PoseFrame& frame) noexcept {
  engine::SceneData& data = state.data();
  // The one seam of the naive mode: chosen here, once a cycle.
  if (data.mode == EvaluationMode::kNaive) return StepEngine<EvaluationMode::kNaive>::step(data, frame);
  return StepEngine<EvaluationMode::kIncremental>::step(data, frame);
}

}  // namespace sg
