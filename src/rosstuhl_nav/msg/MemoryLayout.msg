# The synthetic visual memory the image aligner has loaded (latched).
Header header               # stamp: identifies the load (LoadMemory response stamp)
int32 size                  # number of snapshots; 0 = nothing loaded
string[] places             # the plan's places in travel order
int32[] place_indexes       # index of each place's snapshot in the synthetic memory
int32[] segment_starts      # first index of each segment
bool[] segment_reverse      # whether each segment is travelled reversed
float64[] travel            # [m] odometry distance along the memory to each snapshot (empty: unknown)
MemorySegment[] segments    # the plan's segments as loaded
float64[] segment_taus      # each segment's memory's own failure threshold tau from its tau file (inf: none
                            # usable, detection off there); one per segment, empty when nothing is loaded
geometry_msgs/Pose[] poses  # odometry pose of each snapshot, in the frame of the demonstration it was
                            # recorded in (NaN position: unknown); empty when nothing is loaded
# Multi-experience memories: other teachings of the plan's segments loaded beside them (empty: none).
# Experience number k (AlignerResult.experiences, Hypothesis.experience) is experiences[k - 1]; 0 is the plan's own.
MemorySegment[] experiences
int32[] experience_segments # the plan's segment each experience belongs to
float64[] experience_taus   # each experience's memory's own tau (inf: none usable); empty when no taus are loaded
