#!/usr/bin/env bash
# Re-makes the committed study measurements of recordings/studies/ (the README's tables) with
# the zcoach binary given, each file headed by the command that made it and its wall time.
#
#   scripts/remeasure_studies.sh ZCOACH WHAT...
#
# WHAT is any of: studies (the six 50-participant studies and their calibrations, or one of
# them by name: zpark-proximal, zpark-none, zpark-practice, thunderhill-...), power (the
# repeated studies on Z-Park), benchmark (the estimator benchmark, development and held-out
# seeds, both circuits), oracle (Table II under the coach and the oracle, both circuits),
# assisted6 (the benchmark with six stage-2 trials), calibrate (the population's calibration).
# Thunderhill needs ../shared/tracks/ThunderHill.xodr. Scratch data goes to $SCRATCH
# (default /tmp/zcoach-remeasure; an existing study directory there is resumed, not removed).
set -euo pipefail
cd "$(dirname "$0")/.."
zcoach="$(realpath "$1")"
shift
out=recordings/studies
scratch="${SCRATCH:-/tmp/zcoach-remeasure}"
mkdir -p "$scratch"
th=../shared/tracks/ThunderHill.xodr
profile="$(basename "$(dirname "$zcoach")")"

# header FILE LINE...: the file's comment lines.
header() {
  local file="$1"
  shift
  : >"$file.partial"
  for line in "$@"; do printf '# %s\n' "$line" >>"$file.partial"; done
}

# timed FILE CMD...: CMD's stdout appended to FILE (via FILE.partial), the wall time in its header.
timed() {
  local file="$1"
  shift
  local start end
  start=$(date +%s)
  "$@" >>"$file.partial"
  end=$(date +%s)
  sed -i "1a # (${profile} build, this 2-core VM, $((end - start)) s wall)" "$file.partial"
  mv "$file.partial" "$file"
  echo "wrote $file ($((end - start)) s)" >&2
}

# A study of 50 from a study file: calibration, run, report.
study() {
  local name="$1" what="$2" file="$3"
  shift 3
  local dir="$scratch/$name"
  header "$out/$name.txt" "$what" \
    "zcoach population calibrate $* --study $file" \
    "zcoach study run $dir --participants 50 --jobs 2 $* --study $file" \
    "zcoach study report $dir"
  local start end
  start=$(date +%s)
  {
    "$zcoach" population calibrate "$@" --study "$file"
    echo
    "$zcoach" study run "$dir" --participants 50 --jobs 2 "$@" --study "$file" 2>"$scratch/$name.log"
    "$zcoach" study report "$dir"
  } >>"$out/$name.txt.partial"
  end=$(date +%s)
  sed -i "1a # (${profile} build, this 2-core VM, $((end - start)) s wall in all)" "$out/$name.txt.partial"
  mv "$out/$name.txt.partial" "$out/$name.txt"
  echo "wrote $out/$name.txt ($((end - start)) s)" >&2
}

# One of the six studies by name (circuit-hypothesis).
one_study() {
  case "$1" in
    zpark-proximal) study zpark-proximal "The paper's study on Z-Park (embedded), 50 simulated participants, proximal learning, seed 1" \
      config/studies/zpark.toml ;;
    zpark-none) study zpark-none "The paper's study on Z-Park, 50 simulated participants who do not learn: the null case" \
      config/studies/zpark-none.toml ;;
    zpark-practice) study zpark-practice "The paper's study on Z-Park, 50 simulated participants who learn by the practice hypothesis" \
      config/studies/zpark-practice.toml ;;
    thunderhill-proximal) study thunderhill-proximal "The paper's study on Thunderhill (260 s trials), 50 simulated participants, proximal learning, seed 1" \
      config/studies/thunderhill.toml --track "$th" ;;
    thunderhill-none) study thunderhill-none "The paper's study on Thunderhill, 50 simulated participants who do not learn: the null case" \
      config/studies/thunderhill-none.toml --track "$th" ;;
    thunderhill-practice) study thunderhill-practice "The paper's study on Thunderhill, 50 simulated participants who learn by the practice hypothesis" \
      config/studies/thunderhill-practice.toml --track "$th" ;;
    *) echo "remeasure_studies.sh: unknown study $1" >&2; exit 2 ;;
  esac
}

power() {
  local name="$1" what="$2"
  shift 2
  header "$out/$name.txt" "zcoach study power $*" "$what"
  timed "$out/$name.txt" "$zcoach" study power "$@"
}

for what in "$@"; do
  case "$what" in
    studies)
      for name in zpark-proximal zpark-none zpark-practice thunderhill-proximal thunderhill-none thunderhill-practice; do
        one_study "$name"
      done
      ;;
    zpark-* | thunderhill-*)
      one_study "$what"
      ;;
    power)
      power power-zpark "Z-Park (embedded), the paper's assignment, sizes 10,20,50 nested, seeds 1..20" \
        --studies 20 --jobs 2
      ;;
    benchmark)
      power choices-zpark-equal-rates "Z-Park, equal learning rates, the development seeds 2300-2303" \
        --studies 4 --sizes 50 --models proximal --study config/studies/equal-rates.toml --jobs 2
      power choices-zpark-equal-rates-2400 "Z-Park, equal learning rates, the held-out seeds 2400-2403" \
        --studies 4 --sizes 50 --models proximal --study config/studies/equal-rates.toml --seed 2400 --jobs 2
      power choices-thunderhill-equal-rates "Thunderhill, equal learning rates, the development seeds 2300-2303" \
        --studies 4 --sizes 50 --models proximal --track "$th" --study config/studies/thunderhill-equal-rates.toml --jobs 2
      power choices-thunderhill-equal-rates-2400 "Thunderhill, equal learning rates, the held-out seeds 2400-2403" \
        --studies 4 --sizes 50 --models proximal --track "$th" --study config/studies/thunderhill-equal-rates.toml --seed 2400 --jobs 2
      ;;
    oracle)
      for chooser in coach oracle; do
        power "power-zpark-$chooser" "Z-Park, seeds 2300-2305, the SkillSA skill chosen by the $chooser" \
          --studies 6 --sizes 50 --models practice,proximal --seed 2300 --coach "$chooser" --jobs 2
        power "power-thunderhill-$chooser" "Thunderhill (260 s trials), seeds 2300-2305, the SkillSA skill chosen by the $chooser" \
          --studies 6 --sizes 50 --models practice,proximal --seed 2300 --track "$th" --study config/studies/thunderhill.toml --coach "$chooser" --jobs 2
      done
      ;;
    assisted6)
      { cat config/studies/equal-rates.toml; printf '\n[trials]\nassisted = 6\n'; } >"$scratch/equal-rates-assisted6.toml"
      power choices-zpark-equal-rates-assisted6 "six StrongSA/WeakSA trials in stage 2 instead of the paper's two: config/studies/equal-rates.toml with [trials] assisted = 6" \
        --studies 4 --sizes 50 --models proximal --study "$scratch/equal-rates-assisted6.toml" --jobs 2
      ;;
    calibrate)
      header "$out/calibrate-zpark.txt" "zcoach population calibrate"
      timed "$out/calibrate-zpark.txt" "$zcoach" population calibrate
      header "$out/calibrate-thunderhill.txt" "zcoach population calibrate --track $th --study config/studies/thunderhill.toml"
      timed "$out/calibrate-thunderhill.txt" "$zcoach" population calibrate --track "$th" --study config/studies/thunderhill.toml
      ;;
    *)
      echo "remeasure_studies.sh: unknown measurement $what (studies, power, benchmark, oracle, assisted6, calibrate)" >&2
      exit 2
      ;;
  esac
done
