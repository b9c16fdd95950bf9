# What the indexer knows about one visual memory (dissertation 3.2.1).
string name                 # bag name in snapshots/ (and places/)
int32 snapshot_count
time first_stamp            # stamp of the first and last snapshot
time last_stamp
string[] places             # places in the order they were visited
time[] place_stamps         # when the chair was at each place (places bag)
int32[] place_indexes       # index of the snapshot nearest in time to each place
