// Compiles a job with jobs/flamenco/toonbox_render.js as a Flamenco Manager would, and prints its
// tasks' commands as JSON: `node flamenco-compile.js SETTINGS.json`. `author` and `frameChunker`
// stand in for the Manager's (their documented behaviour: a task has a name, a type and
// commands; frameChunker cuts a frame set into chunks of up to N frames written as ranges). The
// Manager itself is not run here.
"use strict";
const path = require("path");
const fs = require("fs");

function expand(frames) {
  const out = [];
  for (const part of frames.split(",")) {
    const [range, step] = part.trim().split(":");
    const [a, b] = range.split("-").map((n) => parseInt(n, 10));
    for (let f = a; f <= (b === undefined ? a : b); f += step ? parseInt(step, 10) : 1) out.push(f);
  }
  return out;
}

function ranges(frames) {
  const parts = [];
  let start = frames[0];
  for (let i = 1; i <= frames.length; i++) {
    if (i === frames.length || frames[i] !== frames[i - 1] + 1) {
      const end = frames[i - 1];
      parts.push(start === end ? `${start}` : `${start}-${end}`);
      start = frames[i];
    }
  }
  return parts.join(",");
}

global.frameChunker = (frames, size) => {
  const all = expand(frames);
  const chunks = [];
  for (let i = 0; i < all.length; i += size) chunks.push(ranges(all.slice(i, i + size)));
  return chunks;
};

global.author = {
  Task: (name, type) => ({ name, type, commands: [], addCommand(c) { this.commands.push(c); } }),
  Command: (name, parameters) => ({ name, parameters }),
};

const settings = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
const { JOB_TYPE, compileJob } = require(path.join(__dirname, "../../jobs/flamenco/toonbox_render.js"));
for (const s of JOB_TYPE.settings) {
  if (!(s.key in settings) && "default" in s) settings[s.key] = s.default;
}
const job = { settings, tasks: [], addTask(t) { this.tasks.push(t); } };
compileJob(job);
console.log(JSON.stringify(job.tasks.map((t) => ({ name: t.name, type: t.type, commands: t.commands }))));
