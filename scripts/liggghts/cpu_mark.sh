#!/bin/sh
# Called by in.deposit through LIGGGHTS's `shell sh cpu_mark.sh LABEL`: appends to
# cpu_marks.log (in the run folder) a line `LABEL cpu=SECONDS wall=SECONDS` with the
# processor time (user + system) the calling liggghts process has used so far. The
# difference of two marks is the CPU time of the steps between them, the figure to
# compare on a shared machine, where wall time also counts other people's work.
pid=$$
# The caller is an ancestor: LIGGGHTS runs `sh -c "sh cpu_mark.sh LABEL"`.
while [ "$pid" -gt 1 ] && [ "$(cat /proc/"$pid"/comm 2>/dev/null)" != liggghts ]; do
  pid=$(awk '{print $4}' /proc/"$pid"/stat)
done
if [ "$pid" -le 1 ]; then
  echo "$1 cpu=unknown wall=$(date +%s.%N)" >> cpu_marks.log
  exit 0
fi
ticks=$(getconf CLK_TCK)
# Fields 14 and 15 of /proc/PID/stat: user and system time in clock ticks.
cpu=$(awk -v hz="$ticks" '{printf "%.2f", ($14 + $15) / hz}' /proc/"$pid"/stat)
echo "$1 cpu=$cpu wall=$(date +%s.%N)" >> cpu_marks.log
