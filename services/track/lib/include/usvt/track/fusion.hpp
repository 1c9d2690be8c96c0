#pragma once
// Radar-camera fusion beyond the paper's RCM (docs/fusion.md): a track keeps a radar anchor (the range of the
// cluster behind its boxes, and where that cluster projects relative to the box), so that radar can
//   - refuse first-stage pairs whose detection lies at another range (two boats whose boxes overlap),
//   - re-find a track's detection through the cluster when the boxes moved apart (camera sway), and
//   - coast a track through a camera failure (droplets, glare, occlusion) on the cluster alone, with its box
//     placed by the cluster's projection and sized by the range ratio.
// The trackers call these helpers at the same points of their own steps; nothing here knows a tracker.

#include <cstdint>
#include <vector>

#include "usvt/track/config.hpp"
#include "usvt/track/rcm.hpp"
#include "usvt/track/world_state.hpp"
#include "usvt/types/perception.hpp"

namespace usvt::track {

// Per-track radar anchor. Frames are tracker clock steps.
struct RadarAnchor {
  bool valid = false;              // a cluster was seen with this track
  std::uint32_t radar_frame = 0;   // last step a cluster was associated (camera or coasting)
  std::uint32_t camera_frame = 0;  // last camera update
  double range_m = 0.0;            // range of that cluster
  double azimuth_deg = 0.0;
  double x_m = 0.0, y_m = 0.0;  // cluster centroid in the radar frame
  bool offset_valid = false;
  double offset_u_px = 0.0;  // camera box centre minus cluster image-box centre (smoothed)
  double offset_v_px = 0.0;
  double camera_range_m = 0.0;  // range at the camera update the size below comes from (0: unknown)
  bool height_valid = false;
  double height_m = 0.0;  // centroid height of the cluster at the last camera update that had one
  double camera_width_px = 0.0, camera_height_px = 0.0;
  std::uint32_t coast_steps = 0;   // radar-only updates since the last camera update
  std::uint32_t shared_frame = 0;  // last camera update whose cluster also explained another detection
  WorldFilter world;               // the clusters' centroids filtered (world_state.hpp)
};

// The tracker step a fusion helper works at: its frame, the tracker clock's rate, and where the step's
// radar positions are filtered.
struct FusionStep {
  std::uint32_t frame = 0;
  double rate_hz = 0.0;
  const FrameGeometry* geometry = nullptr;  // nullptr: the radar frame
};

// Steps of the tracker clock in `seconds` at `rate_hz` (at least 1 for a positive time).
int fusion_steps(double seconds, double rate_hz);

// A camera update with `box`; `cluster` is the detection's radar evidence cluster (nullptr: none).
void anchor_observe_camera(RadarAnchor& anchor, const BoxTlwh& box, const RadarCluster* cluster,
                           const FusionStep& step, const FusionConfig& config);
// A radar-only update (coasting).
void anchor_observe_radar(RadarAnchor& anchor, const RadarCluster& cluster, const FusionStep& step,
                          const FusionConfig& config);

// Whether `range_m` is within the range gate of the anchor's last range at `frame`. True when
// the anchor is not valid or older than coast_max_s (nothing to compare with).
bool anchor_range_consistent(const RadarAnchor& anchor, double range_m, std::uint32_t frame, double rate_hz,
                             const FusionConfig& config);

// May the track coast at `frame`: camera last seen at most max(coast_max_s, coast_hidden_max_s) ago.
bool anchor_may_coast(const RadarAnchor& anchor, std::uint32_t frame, double rate_hz,
                      const FusionConfig& config);
// Is a coasting track kept without output at `frame`: camera last seen more than coast_max_s ago.
bool anchor_hidden(const RadarAnchor& anchor, std::uint32_t frame, double rate_hz,
                   const FusionConfig& config);
// May a coasting track be held on its prediction in a frame without a radar scan: a cluster was associated
// at most radar_gap_s ago.
bool anchor_may_hold(const RadarAnchor& anchor, std::uint32_t frame, double rate_hz,
                     const FusionConfig& config);

// One track asking for its cluster.
struct AnchorQuery {
  BoxTlwh predicted;                             // the track's predicted box this frame
  const RadarAnchor* anchor = nullptr;           // must be valid
  const RadarVelocityState* velocity = nullptr;  // may be nullptr
};

// For each query, the index of its cluster in `clusters`, or -1. A cluster qualifies when it has an image box
// and min_point_count points, is not `taken`, its image-box centre shifted by the track's offset lies in the
// predicted box grown by image_gate times its size plus image_gate_pad_px, its range passes the range gate,
// with position_gate its centroid is inside the gate of the track's world filter, it passes the height gate,
// and (both sides with
// velocity) its velocity is consistent with the track's at RCM's gate θ_rcm. Each
// cluster goes to at most one query: the pairs are taken by increasing normalised distance (ties: lower
// query, then lower cluster index).
std::vector<int> match_anchor_clusters(const std::vector<AnchorQuery>& queries,
                                       const std::vector<RadarCluster>& clusters,
                                       const std::vector<char>& taken, const FusionStep& step,
                                       const FusionConfig& fusion, const RcmConfig& rcm);

// match_anchor_clusters in two passes with detections_first: first only the clusters in `backing` (those
// behind a detection the camera stages left over), so that a track the camera sees again re-finds its
// detection even where another cluster (a second one of its hull, clutter) is closer; then, for the queries
// still without one, every other cluster not `taken` (coasting). Without detections_first, one pass.
std::vector<int> match_anchor_clusters_detections_first(const std::vector<AnchorQuery>& queries,
                                                        const std::vector<RadarCluster>& clusters,
                                                        const std::vector<char>& taken,
                                                        const std::vector<char>& backing,
                                                        const FusionStep& step, const FusionConfig& fusion,
                                                        const RcmConfig& rcm);

// With refind_min_iou > 0: pairs of coasting tracks (their box comes from the radar, its error is the
// cluster's) and detections left over: IoU at least refind_min_iou and sizes within relaxed_max_size_ratio,
// taken by decreasing IoU (ties: lower track, then lower detection), each once. Per track the detection's
// index, or -1.
std::vector<int> refind_coasting_pairs(const std::vector<BoxTlwh>& tracks,
                                       const std::vector<BoxTlwh>& detections, const FusionConfig& config);

// The height gate (height_gate_m > 0): the cluster's centroid height within max(height_gate_m,
// height_gate_frac x its range) of the one at the anchor's last camera update with a cluster (true when
// off or not known).
bool anchor_height_consistent(const RadarAnchor& anchor, const RadarCluster& cluster,
                              const FusionConfig& config);

// May a lost track still be revived at the step (and so be kept past the tracker's lost buffer): revive_max_s
// > 0, its world filter in ENU with coast_min_updates updates, its last cluster at most revive_max_s old.
bool anchor_revivable(const RadarAnchor& anchor, const FusionStep& step, const FusionConfig& config);

// A lost track that a new detection may revive, and a detection that would start a track.
struct ReviveQuery {
  const RadarAnchor* anchor = nullptr;
};
struct ReviveCandidate {
  BoxTlwh box;
  const RadarCluster* cluster = nullptr;  // the detection's radar evidence cluster (nullptr: none)
};

// Per query, the candidate that revives it, or -1. A pair needs an anchor_revivable track (and the step's
// geometry in ENU); the candidate's cluster usable, inside the filter's gate (revive_gate_chi2) and inside no
// other query's gate (ambiguous: a birth as without radar), its range within the range gate, and the
// detection's size within relaxed_max_size_ratio of the track's last camera box scaled by the range ratio
// (unscaled when that update had no cluster).
// Pairs are taken by increasing distance (ties: lower query, then lower candidate), each once.
std::vector<int> revive_lost_pairs(const std::vector<ReviveQuery>& queries,
                                   const std::vector<ReviveCandidate>& candidates, const FusionStep& step,
                                   const FusionConfig& config);

// Where the track's box is, by the cluster: centred at the cluster's image-box centre plus the track's
// offset, sized by the last camera box times the range ratio (the predicted box's size without a range).
BoxTlwh anchor_coast_box(const RadarAnchor& anchor, const RadarCluster& cluster, const BoxTlwh& predicted);

// Whether a coast onto `coast_box` is held on the prediction instead (fusion.coast_hold_iou): the boxes
// overlap at an IoU below the threshold.
bool coast_holds(const BoxTlwh& coast_box, const BoxTlwh& predicted, const FusionConfig& config);

// The radar position of a track's output: its anchor's last cluster, when at most coast_max_s old, and its
// world-frame state (with the step's ego pose).
void anchor_fill_output(const RadarAnchor& anchor, const FusionStep& step, const FusionConfig& config,
                        TrackOutput& out);

// A detection box whose size is within relaxed_max_size_ratio of the predicted box (both sides).
bool relaxed_size_compatible(const BoxTlwh& detection, const BoxTlwh& predicted, const FusionConfig& config);
// Whether a relaxed pair's detection sits where the track's own offset from its cluster puts it
// (fusion.relaxed_offset_gate x the predicted box's width and height; true when off or no offset is known):
// a cluster that merged two adjacent hulls explains both boats' detections, the offset tells them apart.
bool relaxed_offset_consistent(const BoxTlwh& detection, const BoxTlwh& predicted, const RadarAnchor& anchor,
                               const RadarCluster& cluster, const FusionConfig& config);
// Whether relaxed pairs are open to the track at `frame`: not while its cluster explained another
// detection too at a camera update at most fusion.relaxed_shared_s ago (always open when that is 0). A
// cluster that merged two adjacent hulls explains either boat's detection, so it cannot say whose it is.
bool relaxed_unshared(const RadarAnchor& anchor, const FusionStep& step, const FusionConfig& config);
// Whether a coast is held on the prediction because the track's cluster was shared as above
// (fusion.shared_hold): that cluster's position is both boats' at once.
bool coast_shared_held(const RadarAnchor& anchor, const FusionStep& step, const FusionConfig& config);

}  // namespace usvt::track
