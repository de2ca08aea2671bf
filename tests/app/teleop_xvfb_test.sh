#!/usr/bin/env bash
# teleop headless: under Xvfb, synthetic key presses (xdotool) take control
# from the rule-based controller and steer, a screenshot (xwd) must show the
# supervision overlay, and the log must record the override.
# usage: teleop_xvfb_test.sh path/to/colonsim
set -euo pipefail
colonsim=$1
for tool in Xvfb xdotool xwd /usr/bin/convert; do
  command -v "$tool" > /dev/null || { echo "missing $tool: run tools/setup.sh (xvfb xdotool x11-apps imagemagick)"; exit 1; }
done
tmp=$(mktemp -d)
display=":$((90 + RANDOM % 400))"
Xvfb "$display" -screen 0 1280x1100x24 -nolisten tcp > "$tmp/xvfb.log" 2>&1 &
xvfb=$!
trap 'kill $xvfb 2> /dev/null || true; kill $teleop 2> /dev/null || true; rm -rf "$tmp"' EXIT
export DISPLAY=$display XDG_RUNTIME_DIR=$tmp
for _ in $(seq 50); do xwd -root -silent > /dev/null 2>&1 && break; sleep 0.1; done  # the server is up

# at most 60 s of simulated time; q ends it sooner
"$colonsim" teleop --colon C0 --controller rule-based --out "$tmp/run" --max-steps 1800 > "$tmp/teleop.log" 2>&1 &
teleop=$!
window=$(timeout 60 xdotool search --sync --onlyvisible --name "colonsim teleop" | head -1)
# a window named but not yet mapped refuses the focus (BadMatch): try again
for _ in $(seq 20); do xdotool windowfocus --sync "$window" 2> /dev/null && break; sleep 0.2; done
xdotool mousemove --window "$window" 50 50
sleep 1
xdotool key space                 # take control: an override
xdotool key Left Left Left w      # steer left, start inserting

# pixels of a colour in the screenshot
count() { /usr/bin/convert "$tmp/shot.png" -fuzz "$2" -fill black +opaque "$1" -fill white -opaque "$1" \
            -colorspace gray -format "%[fx:round(mean*w*h)]" info:; }
# under a loaded machine the window repaints late: shoot until the overlay shows, at most 30 s
red=0
for _ in $(seq 30); do
  sleep 1
  xwd -root -silent > "$tmp/shot.xwd"
  /usr/bin/convert "xwd:$tmp/shot.xwd" "$tmp/shot.png"
  red=$(count "rgb(255,0,0)" 8%)  # "supervision" while the user drives
  [ "$red" -gt 300 ] && break
done
xdotool key space                 # give control back
sleep 0.5
xdotool key q
wait $teleop || { cat "$tmp/teleop.log"; echo "FAIL: teleop exited with an error"; exit 1; }
cat "$tmp/teleop.log"

green=$(count "rgb(40,230,60)" 10%)  # the detected lumen point
echo "screenshot: $red red px (supervision), $green green px (lumen point)"
[ "$red" -gt 300 ] || { echo "FAIL: no 'supervision' text in the screenshot"; exit 1; }
[ "$green" -gt 30 ] || { echo "FAIL: no lumen point in the screenshot"; exit 1; }

# the log: eval's files, one override, user-driven steps marked 1
for f in episodes.csv summary.json trajectory_0.csv; do
  [ -s "$tmp/run/$f" ] || { echo "FAIL: $f missing"; exit 1; }
done
overrides=$(grep -A2 '"interventions_override"' "$tmp/run/summary.json" | grep '"mean"' | tr -dc '0-9.')
echo "interventions_override: $overrides"
[ "$overrides" = "1" ] || [ "$overrides" = "1.0" ] || { echo "FAIL: expected 1 override"; exit 1; }
column=$(head -1 "$tmp/run/trajectory_0.csv" | tr ',' '\n' | grep -n '^supervision$' | cut -d: -f1)
user_steps=$(awk -F, -v c="$column" 'NR > 1 && $c == 1' "$tmp/run/trajectory_0.csv" | wc -l)
echo "steps driven by the user after the override: $user_steps"
[ "$user_steps" -gt 10 ] || { echo "FAIL: the user's steps are not in the trajectory"; exit 1; }
echo "PASS"
