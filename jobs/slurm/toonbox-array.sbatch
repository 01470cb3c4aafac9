#!/usr/bin/env bash
# A toonbox sequence as a Slurm array job: task I of an array of N renders chunk I/N of the frame
# set (N contiguous parts, as even as they go). Submit:
#
#   sbatch --array=0-3 jobs/slurm/toonbox-array.sbatch SCENE FRAMES 'out/frame-{frame:04}.png' [OPTIONS...]
#
# SCENE is a scene file (or a model), FRAMES a toonbox frame set (48, 0-239, 1-3,5,7-20:2), the
# third argument the output pattern, and OPTIONS any other `toonbox render` options (--size,
# --fps, --orbit...). Every task runs with --resume: a task Slurm requeues, or one you submit
# again, keeps the frames it finished (complete and stamped with the same inputs) and renders the
# rest. To run one task again on its own (here task 2 of 4), give the array's size, since
# Slurm's own count is then 1:
#
#   TOONBOX_CHUNKS=4 sbatch --array=2 jobs/slurm/toonbox-array.sbatch SCENE FRAMES PATTERN [OPTIONS...]
#
# Each task's stderr carries one JSON line per frame (--progress json). The exit status tells
# Slurm's users what failed: 1 bad input (fix the job), 2 no GPU adapter on this node, 3
# interrupted (scancel, a time limit: complete frames are kept), 4 the GPU was lost or out of
# memory (retry elsewhere). TOONBOX names the toonbox binary (default: `toonbox` on PATH).
#SBATCH --job-name=toonbox
#SBATCH --output=toonbox-%A_%a.log
#SBATCH --cpus-per-task=1
# Slurm sends SIGTERM before it kills: toonbox then finishes the frame it is writing and stops.
#SBATCH --signal=TERM@30
set -euo pipefail

if [ $# -lt 3 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 SCENE FRAMES OUTPUT-PATTERN [toonbox render options...]" >&2
  exit 1
fi
: "${SLURM_ARRAY_TASK_ID:?this script is an array job: submit it with sbatch --array=0-(N-1)}"
scene=$1
frames=$2
output=$3
shift 3
chunks=${TOONBOX_CHUNKS:-${SLURM_ARRAY_TASK_COUNT:?}}

exec "${TOONBOX:-toonbox}" render "$scene" --frames "$frames" -o "$output" \
  --chunk "$SLURM_ARRAY_TASK_ID/$chunks" --resume --progress json "$@"
