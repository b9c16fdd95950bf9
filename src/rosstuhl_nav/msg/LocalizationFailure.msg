# Published once when the localizer gives up (4.1): the best IDF stayed above tau too long.
Header header
string reason
float32 idf                 # the best IDF when it fired
float32 duration            # how long the IDF had been above tau [s]
