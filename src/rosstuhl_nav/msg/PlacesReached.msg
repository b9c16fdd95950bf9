# Places reached so far along the loaded synthetic memory (3.2.3).
Header header
string[] places             # in travel order
