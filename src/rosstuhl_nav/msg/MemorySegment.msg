# One segment of a synthetic visual memory (dissertation 3.2.2): the snapshots
# of a visual memory between two places.
string memory      # name of the visual memory (bag name in the snapshots storage)
time start         # when the chair was at the segment's intermediate origin (places bag)
time end           # when the chair was at the segment's intermediate goal (places bag)
bool reverse       # true: travel the segment against its demonstration direction
