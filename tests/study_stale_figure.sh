#!/bin/sh
# study_stale_figure: a figure this run could not write is "not available" in
# its report.html, never an earlier run's file of the same name.  The earlier
# file is made immutable (chattr +i, root on ext4 or tmpfs), so the new figure
# cannot replace it; skipped (77) where chattr cannot do that.
# usage: study_stale_figure.sh STUDY_DRIVER QUICK_OUT MODELS_DIR DATA_DIR WORK_DIR
drv=$1 models=$3 data=$4 work=$5 # $2: the quick study (unused)
d=$work/stale
[ -d "$d" ] && chattr -i "$d/fig7_3_normal_kinematics.png" 2>/dev/null
rm -rf "$d" && mkdir -p "$d" || exit 1
old=$d/fig7_3_normal_kinematics.png
# an "earlier run's" Fig. 7.3: a PNG signature and bytes no figure has
{ printf '\211PNG\r\n\032\n'; echo "an earlier run's figure 7.3"; } > "$old" || exit 1
chattr +i "$old" 2>/dev/null || { echo "chattr +i unsupported here"; exit 77; }
trap 'chattr -i "$old" 2>/dev/null' EXIT
"$drv" --quick --out "$d" --models-dir "$models" --data "$data" > "$work/stale.log" 2>&1
rc=$?
[ $rc -eq 1 ] || { echo "exit $rc, 1 expected (an output failed)"; cat "$work/stale.log"; exit 1; }
grep -q 'FAILED  fig7_3_normal_kinematics.png' "$work/stale.log" ||
  { echo "no FAILED line for Fig. 7.3"; cat "$work/stale.log"; exit 1; }
grep -q 'not available (this run did not write it): Fig. 7.3' "$d/report.html" ||
  { echo "report.html does not say Fig. 7.3 is not available"; exit 1; }
b64=$(base64 -w0 "$old")
if grep -qF "$b64" "$d/report.html"; then
  echo "report.html embeds the earlier run's file as Fig. 7.3"
  exit 1
fi
# the figures this run did write are embedded
grep -q 'alt="Fig. 7.4' "$d/report.html" || { echo "Fig. 7.4 missing from the report"; exit 1; }
echo "stale Fig. 7.3 not shown; this run's figures are"
