# VCA of one current view against the snapshots of the aligner's window
# (dissertation 3.2.3). All arrays have one entry per snapshot in the window.
Header header          # stamp of the current view that was aligned
float32[] headings     # relative heading of the current view to each snapshot [rad], + = left (CCW)
float32[] idfs         # image difference at the best shift (lower = more similar)
time[] stamps          # when each snapshot was captured
int32[] indexes        # index of each snapshot in the synthetic visual memory
bool[] reverse         # whether each snapshot belongs to a reversed segment
float32[] offsets      # off-route direction Tx to each snapshot (omnicam.off_route, dissertation 4.4):
                       # > 0 = the chair is right of the taught route, magnitude = confidence; empty = not computed
# A runtime cascade (TVCC, dissertation 4.2; the aligner's ~cascade_file): the same view compared in each
# deeper stage with the same snapshots; empty without one.  Stage s's entry for snapshot k is at
# [s * len(indexes) + k].
string[] stage_names    # stages 1.. in order
float32[] stage_taus    # each stage's tau
float32[] stage_idfs    # each stage's best IDF against each snapshot
float32[] stage_headings  # [rad], + = left: each stage's whole-column heading to each snapshot
# Multi-experience memories: the experience each entry's numbers come from (0: the plan's own memory, k:
# MemoryLayout.experiences[k - 1]); per view one experience wins (the lowest IDF over the window).
int32[] experiences
