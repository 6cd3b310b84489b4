# Writes the .java files under SRC, one per line, to OUT (a javac @argfile).
file(GLOB_RECURSE _sources ${SRC}/*.java)
string(REPLACE ";" "\n" _lines "${_sources}")
file(WRITE ${OUT} "${_lines}\n")
