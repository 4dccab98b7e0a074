#!/usr/bin/env bash
# The skill discovery of issue 5 end to end on the default track, as the README reports it:
# five expert laps recorded by the process set (`--input expert`), eight simulated participants
# through the paper's protocol (their virtual coach's feedback on coach/feedback), the feedback
# clustered into 8 clusters, CompILE trained on the laps with the language term, and the
# with/without comparison over seeds 1-5 (with the paired t-test).
#
# usage: scripts/skills_study.sh [DIR]   (release binaries in target/release; DIR keeps the
#        recordings between runs, default /tmp/zcoach-skills-study)
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-/tmp/zcoach-skills-study}"
z=target/release/zcoach
mkdir -p "$dir"
[ -f "$dir/EXPERT-laps.mcap" ] ||
  "$z" up --study config/studies/expert-laps.toml --participant EXPERT --session laps \
    --input expert --out "$dir" >/dev/null 2>&1
for i in $(seq -w 1 8); do
  [ -f "$dir/P-$i-skills.mcap" ] && continue
  "$z" up --participant "P-$i" --session skills --out "$dir" >/dev/null 2>&1
done
rm -f "$dir/feedback.json" "$dir/skills.json" "$dir/skills.json.model.json"
"$z" feedback cluster "$dir"/P-*-skills.mcap --out "$dir/feedback.json"
time "$z" segments train --expert "$dir/EXPERT-laps.mcap" --feedback "$dir/feedback.json" \
  --out "$dir/skills.json"
"$z" segments compare --expert "$dir/EXPERT-laps.mcap" --feedback "$dir/feedback.json" \
  --seeds 1,2,3,4,5
