#!/usr/bin/env bash
# Whether a change changed vimu's output: runs two builds (e.g. a worktree of
# the previous commit and this one) on the same settings and compares the bytes. Every
# built-in profile, static and course motion, classic and CAN FD framing, the truth file, a
# fed motion (vimu synth's course), the boards' serial stream with every error term on
# (native_sim), the core's digest over every configuration, native and portable
# (tests/bench/output_digest: frames, serial bytes, truth, biases), and the host side: faults
# injected, decoded, replayed by vimu host, analysed by vimu allan, a synthesized dataset and bag.
# Usage: tools/compare-output.sh OLD_BUILD_DIR NEW_BUILD_DIR [SAMPLES]   (build dirs of the release preset)
# e.g.:  git worktree add /tmp/vimu-old HEAD~1 && (cd /tmp/vimu-old && cmake --preset release &&
#        cmake --build build/release --target vimu vimu_native_sim firmware_output_digest firmware_output_digest_portable) &&
#        tools/compare-output.sh /tmp/vimu-old/build/release build/release
set -euo pipefail
old=${1:?old build dir}; new=${2:?new build dir}; samples=${3:-20000}
work=$(mktemp -d "${TMPDIR:-/tmp}/vimu-compare.XXXXXX")
trap 'rm -rf "$work"' EXIT
differ=0 same=0
compare() {  # NAME FILE-SUFFIX: compares $work/old.SUFFIX with $work/new.SUFFIX
  if cmp -s "$work/old.$2" "$work/new.$2" && [ -s "$work/new.$2" ]; then
    same=$((same + 1))
  else
    differ=$((differ + 1)); echo "DIFFERENT: $1"
  fi
}
for profile in course euroc-adis16448 icm-42688-p bmi088; do
  for motion in static course; do
    for framing in candump candump-fd; do
      for side in old new; do
        build=$old; [ "$side" = new ] && build=$new
        "$build/tools/vimu" emulate --fast --count "$samples" --seed 7 --profile "$profile" --motion "$motion" \
          --link "$framing:$work/$side.log" --truth "$work/$side.truth" 2>/dev/null
      done
      for side in old new; do cut -d' ' -f2- "$work/$side.log" >"$work/$side.frames"; done  # the stamps are wall time
      compare "$profile $motion $framing" frames
      compare "$profile $motion truth" truth
    done
    for errors in profile all; do
      for side in old new; do
        build=$old; [ "$side" = new ] && build=$new
        "$build/boards/native_sim/vimu_native_sim" "profile=$profile" "motion=$motion" seed=11 "count=$samples" \
          "errors=$errors" >"$work/$side.serial"
      done
      compare "$profile $motion native_sim errors=$errors" serial
    done
  done
done
# A fed motion: 20 s of the course from vimu synth (emulate stops where the feed ends).
"$new/tools/vimu" synth --course --noise-off --duration 20 --camera-rate 0 --output "$work/feed" >/dev/null
for side in old new; do
  build=$old; [ "$side" = new ] && build=$new
  "$build/tools/vimu" emulate --fast --count 5000 --seed 3 --motion "feed:$work/feed/mav0/imu0/data.csv" \
    --link "candump-fd:$work/$side.log" 2>/dev/null || true
  cut -d' ' -f2- "$work/$side.log" >"$work/$side.frames"
done
compare "fed motion" frames
# The host side on the same input: every fault kind injected (classic), that log decoded,
# replayed by vimu host (its logs), analysed by vimu allan (JSON and twin profile), and a short
# synthesized dataset with camera features and an MCAP bag.
faults=(--inject corrupt:rate=0.05,bits=2 --inject frozen:rate=0.01,length=3 --inject drop:rate=0.01
  --inject duplicate:rate=0.01 --inject reorder:rate=0.01 --inject stuck:rate=0.001,length=5 --inject outlier:rate=0.001)
for side in old new; do
  build=$old; [ "$side" = new ] && build=$new
  "$build/tools/vimu" emulate --fast --count "$samples" --seed 3 --profile icm-42688-p --link "candump:$work/$side.log" \
    "${faults[@]}" 2>/dev/null
  cut -d' ' -f2- "$work/$side.log" >"$work/$side.frames"
done
compare "every fault kind injected" frames
cp "$work/new.log" "$work/faulted.log"
for side in old new; do
  build=$old; [ "$side" = new ] && build=$new
  "$build/tools/vimu" decode "$work/faulted.log" --format csv --summary-json "$work/$side.summary" >"$work/$side.decoded" \
    2>"$work/$side.verdicts" || true
  rm -rf "$work/$side.hostlogs"
  "$build/tools/vimu" host --link "candump:$work/faulted.log" --log-dir "$work/$side.hostlogs" >/dev/null 2>&1 || true
  cat "$work/$side.hostlogs"/imu0.csv "$work/$side.hostlogs"/trajectory0.tum "$work/$side.hostlogs"/allan0.json >"$work/$side.hosted" 2>/dev/null || true
  "$build/tools/vimu" allan "$work/faulted.log" --gaps split --json "$work/$side.allan" --profile-out "$work/$side.twin" \
    >/dev/null 2>&1 || true
  "$build/tools/vimu" allan "$work/faulted.log" --gaps split --terms QNK >"$work/$side.allan_terms" 2>&1 || true
  rm -rf "$work/$side.synth"
  "$build/tools/vimu" synth --course --duration 5 --camera course --features --mcap "$work/$side.mcap" \
    --output "$work/$side.synth" >/dev/null 2>&1 || true
  (cd "$work/$side.synth" && find . -type f | sort | xargs cat) >"$work/$side.dataset"
done
compare "decode of the faulted log" decoded
compare "decode's per-node verdicts (stderr)" verdicts
compare "decode --summary-json" summary
compare "vimu host's logs of the faulted log" hosted
compare "vimu allan --json of the faulted log" allan
compare "vimu allan --profile-out of the faulted log" twin
compare "vimu allan --terms QNK report" allan_terms
compare "vimu synth dataset with camera features" dataset
compare "vimu synth MCAP bag" mcap
# A device profile with every key, and the twin above, emulated: the profile reader and its
# conversion to the firmware's configuration (INFO frames carry the configuration's hash).
cat >"$work/every_key.yaml" <<'PROFILE'
vimu_profile: 1
name: every key
rate_hz: 200
gyro_full_scale_dps: 500
accel_full_scale_g: 8
gyro:
  output_lsb: 0.0001
  all:
    white_noise_density: 0.0007
    output_filter_samples: 2
    quantization_noise: 2.5e-5
    bias_random_walk: 6.7e-6
    gauss_markov: [{sigma: 0.00024, time_s: 113}, {sigma: 0.0001, time_s: 7}]
    sinusoids: [{amplitude: 0.0066, frequency_hz: 19.6}, {amplitude: 0.001, frequency_hz: 3}, {amplitude: 0.002, frequency_hz: 41}]
    oscillations: [{sigma: 0.0052, frequency_hz: 19.9, time_s: 0.18}]
    turn_on_bias_sigma: 0.001
    bias_offset: -0.002
accel:
  output_lsb: 0
  x: {white_noise_density: 0.002, bias_random_walk: 4e-5, bias_offset: 0.03}
  y: {white_noise_density: 0.0021, quantization_noise: 1e-4, turn_on_bias_sigma: 0.01}
  z: {white_noise_density: 0.0022, gauss_markov: [{sigma: 0.001, time_s: 50}]}
PROFILE
cp "$work/new.twin" "$work/twin.yaml" 2>/dev/null || true
for profile in every_key twin; do
  for side in old new; do
    build=$old; [ "$side" = new ] && build=$new
    "$build/tools/vimu" emulate --fast --count "$samples" --seed 5 --profile-file "$work/$profile.yaml" \
      --link "candump:$work/$side.log" >/dev/null 2>&1 || true
    cut -d' ' -f2- "$work/$side.log" >"$work/$side.frames" 2>/dev/null || true
  done
  compare "vimu emulate --profile-file ($profile)" frames
done
# Every profile x motion x encoding x error set x truth pose at the core's interface, native and on
# the portable 128-bit arithmetic with the MCU's options (tests/bench/output_digest), where both
# builds have the digest (it came after 2026-12-23's 8fa84ee).
for digest in firmware_output_digest firmware_output_digest_portable; do
  if [ -x "$old/tests/bench/output_digest/$digest" ] && [ -x "$new/tests/bench/output_digest/$digest" ]; then
    for side in old new; do
      build=$old; [ "$side" = new ] && build=$new
      "$build/tests/bench/output_digest/$digest" "$samples" >"$work/$side.digest"
    done
    compare "$digest ($(grep -vc refused "$work/new.digest") configurations)" digest
  else
    echo "compare-output: $digest is not in both builds; not compared"
  fi
done
echo "compare-output: $same identical, $differ different ($samples samples each)"
[ "$differ" -eq 0 ]
