# Places reached so far along the loaded synthetic memory (3.2.3).
Header header               # stamp: the LoadMemory stamp of the memory these places belong to
string[] places             # in travel order
