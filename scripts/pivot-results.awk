# Pivots fss eval's results.csv into a markdown table: one row per scene, one column per
# technique, the value of column `col` (1-based) with `fmt` (default %.4f). Scenes listed in
# `held` (space-separated stems) are marked "held out", the others "train" when `held` is set.
# The last column is `ratio_num / ratio_den` (two technique labels) when both are given;
# `only` (space-separated labels) keeps just those techniques' columns.
#   awk -F, -v col=10 [-v fmt=%.4f] [-v held="a b"] [-v ratio_num=fuzzy:16 -v ratio_den=sampled:64] \
#       -f scripts/pivot-results.awk results.csv
NR == 1 { split(only, o, " "); for (k in o) keep[o[k]] = 1; next }
{
  if (only != "" && !($2 in keep) && $2 != ratio_num && $2 != ratio_den) next
  scene = $1; sub(/^analytic_/, "", scene)
  if (!(scene in seen_scene)) { seen_scene[scene] = 1; scenes[++ns] = scene }
  if (!($2 in seen_tech) && (only == "" || $2 in keep)) { seen_tech[$2] = 1; techs[++nt] = $2 }
  value[scene, $2] = $col
}
END {
  if (fmt == "") fmt = "%.4f"
  split(held, h, " "); for (k in h) { x = h[k]; sub(/^analytic_/, "", x); is_held[x] = 1 }
  line = "| scene |"; rule = "|---|"
  for (t = 1; t <= nt; ++t) { line = line " " techs[t] " |"; rule = rule "---:|" }
  if (ratio_num != "") { line = line " " ratio_num " / " ratio_den " |"; rule = rule "---:|" }
  print line; print rule
  for (s = 1; s <= ns; ++s) {
    name = scenes[s]
    if (held != "") name = name (is_held[scenes[s]] ? " (held out)" : " (train)")
    line = "| " name " |"
    for (t = 1; t <= nt; ++t) {
      v = value[scenes[s], techs[t]]
      line = line " " (v == "" ? "" : sprintf(fmt, v)) " |"
      sum[t] += v; cnt[t] += (v != "")
    }
    if (ratio_num != "") {
      d = value[scenes[s], ratio_den]
      line = line " " (d > 0 ? sprintf("%.2fx", value[scenes[s], ratio_num] / d) : "") " |"
    }
    print line
  }
  line = "| mean |"
  for (t = 1; t <= nt; ++t) line = line " " (cnt[t] ? sprintf(fmt, sum[t] / cnt[t]) : "") " |"
  if (ratio_num != "") line = line " |"
  print line
}
