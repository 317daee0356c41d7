# Turns OUT/manifest.tsv (pipelines/manifest.sh) into make variables for pipelines/dnf.mk:
# ALL_NAMES, TRAIN_NAMES, TEST_NAMES and SRC_<name> (the sequence file of each name).
NR == 1 {
  for (i = 1; i <= NF; i++) col[$i] = i
  if (!("file" in col) || !("name" in col) || !("split" in col)) {
    print "manifest-to-make: error: manifest needs file, name and split columns (" FILENAME ")" > "/dev/stderr"
    exit 3
  }
  next
}
NF == 0 { next }
{
  name = $col["name"]; file = $col["file"]; sp = $col["split"]
  if (name !~ /^[A-Za-z0-9_.+-]+$/) {
    print "manifest-to-make: error: sequence name '" name "' has characters make cannot use (" FILENAME ")" > "/dev/stderr"
    exit 3
  }
  if (name in seen) {
    print "manifest-to-make: error: two sequences are named '" name "' (" FILENAME ")" > "/dev/stderr"
    exit 3
  }
  if (file ~ /[ \t:]/) {
    print "manifest-to-make: error: path '" file "' has spaces or colons, which make cannot use (" FILENAME ")" > "/dev/stderr"
    exit 3
  }
  seen[name] = 1
  all = all " " name
  if (sp == "train") train = train " " name
  else if (sp == "test") test = test " " name
  src[name] = file
  order[++count] = name
}
END {
  print "# Generated from " FILENAME " by pipelines/manifest-to-make.awk; do not edit."
  print "ALL_NAMES :=" all
  print "TRAIN_NAMES :=" train
  print "TEST_NAMES :=" test
  for (i = 1; i <= count; i++) print "SRC_" order[i] " := " src[order[i]]
}
