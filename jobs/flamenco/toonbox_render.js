// A toonbox sequence as a Flamenco job type. Copy this file into the `scripts` folder beside the
// flamenco-manager executable (Flamenco's "Job Types" documentation); the Manager then offers
// "toonbox render" jobs. Each task renders one chunk of the frame set with toonbox's own frame-set
// syntax (Flamenco's frameChunker yields chunks like "1-12", which `toonbox render --frames`
// reads), with --orbit-frames set to the whole sequence's length so every task turns the camera
// alike, and --resume so a task Flamenco requeues keeps the frames it finished.
//
// The tasks are of type "misc" and run `toonbox` through Flamenco's `exec` command: give the
// workers that run them toonbox on their PATH (or set the Toonbox setting to its path).
// Checked against Flamenco's documented job-type format; not run on a Flamenco Manager here.

const JOB_TYPE = {
  label: "toonbox render",
  description: "Render a toonbox scene's frames, a chunk per task",
  settings: [
    { key: "toonbox", type: "string", default: "toonbox", description: "The toonbox binary on the workers" },
    { key: "scene", type: "string", subtype: "file_path", required: true, description: "Scene file (or a model)" },
    { key: "frames", type: "string", required: true, default: "0-239", description: "Frame set: 0-239, 1-3,5,7-20:2" },
    { key: "chunk_size", type: "int32", default: 34, description: "Frames per task (34 or more keeps a process's start-up under a tenth of its task)" },
    { key: "output", type: "string", subtype: "file_path", required: true, description: "Output pattern with {frame} or {frame:04}" },
    { key: "size", type: "string", default: "1280x720" },
    { key: "fps", type: "float", default: 24.0 },
    { key: "orbit", type: "float", default: 0.0, description: "Degrees the camera turns over the sequence" },
  ],
};

// The frame after the last of a frame set written as toonbox and Flamenco write them.
function frameSetEnd(frames) {
  let last = 0;
  for (const part of frames.split(",")) {
    const range = part.trim().split(":")[0];
    const bounds = range.split("-").map((n) => parseInt(n, 10));
    last = Math.max(last, bounds[bounds.length - 1]);
  }
  return last + 1;
}

function compileJob(job) {
  const settings = job.settings;
  if (!settings.output.includes("{frame")) {
    throw "toonbox render: the output needs {frame} or {frame:04} in its name";
  }
  const orbitFrames = frameSetEnd(settings.frames);
  for (const chunk of frameChunker(settings.frames, settings.chunk_size)) {
    const task = author.Task(`render-${chunk}`, "misc");
    task.addCommand(
      author.Command("exec", {
        exe: settings.toonbox,
        args: [
          "render", settings.scene,
          "--frames", chunk,
          "--orbit-frames", String(orbitFrames),
          "--orbit", String(settings.orbit),
          "--fps", String(settings.fps),
          "--size", settings.size,
          "-o", settings.output,
          "--resume",
        ],
      }),
    );
    job.addTask(task);
  }
}

// For a harness (Node's require): Flamenco itself reads JOB_TYPE and compileJob as globals.
if (typeof module !== "undefined") {
  module.exports = { JOB_TYPE, compileJob, frameSetEnd };
}
