# The localizer's hypothesis: where in the synthetic memory the chair is (3.2.3, 4.1).
Header header               # stamp of the current view it was computed from
int32 index                 # snapshot index in the synthetic visual memory; -1 = none yet
float32 heading             # relative heading to that snapshot [rad], + = left (CCW)
float32 idf                 # image difference to that snapshot (lower = more similar)
bool reverse                # the snapshot belongs to a reversed segment
bool localized              # false while the best IDF exceeds the failure threshold tau
float32 offset              # off-route direction Tx to that snapshot (> 0 = right of the route); NaN = not computed
int32 experience            # which experience the numbers come from: 0 the plan's own memory, k MemoryLayout.experiences[k - 1]
