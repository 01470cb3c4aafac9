# A toonbox sequence as an Open Job Description job (the job format of AWS Deadline Cloud). The
# step's tasks are chunks of the frame set (OpenJD's TASK_CHUNKING): each task gets its frames as
# a range expression ("0-11"), which is toonbox's own frame-set syntax, and renders them with
# --resume, so a task the scheduler runs again keeps the frames it finished. --orbit-frames gives
# every task the whole sequence's length, so the camera turns alike whichever frames a task has.
#
# Run it on this machine:
#   openjd run jobs/openjd/toonbox-render.yaml -p Scene=$PWD/scenes/islands.ron \
#     -p Frames=0-47 -p FramesPerTask=12 -p OutputDir=$PWD/out
# Submit it to Deadline Cloud: deadline bundle submit (with this file as the bundle's template).
specificationVersion: 'jobtemplate-2023-09'
extensions:
  - TASK_CHUNKING
name: 'toonbox render {{Param.Frames}}'
parameterDefinitions:
  - name: Toonbox
    type: STRING
    description: The toonbox binary (a path, or a name on the worker's PATH).
    default: toonbox
  - name: Scene
    type: PATH
    objectType: FILE
    dataFlow: IN
    description: The scene file (or a model) to render.
  - name: Frames
    type: STRING
    description: The frame set, in toonbox's and OpenJD's range syntax (0-239, 1-3,5,7-20:2).
    default: '0-239'
  - name: FrameCount
    type: INT
    description: The whole sequence's length, the turn of --orbit is spread over (its last frame + 1).
    default: 240
    minValue: 1
  - name: FramesPerTask
    type: INT
    description: >-
      Frames in one task. A task starts a process (about half a second on the software GPU, see
      the README's "Rendering on a farm"): 34 or more keeps that under a tenth of the task.
    default: 34
    minValue: 1
  - name: OutputDir
    type: PATH
    objectType: DIRECTORY
    dataFlow: OUT
    description: Where the frames go.
  - name: OutputName
    type: STRING
    description: The frames' names in OutputDir, with {frame} or {frame:04}.
    default: 'frame-{frame:04}.png'
  - name: Size
    type: STRING
    default: '1280x720'
  - name: Fps
    type: STRING
    default: '24'
  - name: Orbit
    type: STRING
    description: Degrees the camera turns about its target over FrameCount frames (0 for none).
    default: '0'
steps:
  - name: Render
    parameterSpace:
      taskParameterDefinitions:
        - name: Frame
          type: CHUNK[INT]
          range: '{{Param.Frames}}'
          chunks:
            defaultTaskCount: '{{Param.FramesPerTask}}'
            rangeConstraint: CONTIGUOUS
    script:
      actions:
        onRun:
          command: '{{Param.Toonbox}}'
          args:
            - render
            - '{{Param.Scene}}'
            - --frames
            - '{{Task.Param.Frame}}'
            - --orbit-frames
            - '{{Param.FrameCount}}'
            - --orbit
            - '{{Param.Orbit}}'
            - --fps
            - '{{Param.Fps}}'
            - --size
            - '{{Param.Size}}'
            - -o
            - '{{Param.OutputDir}}/{{Param.OutputName}}'
            - --resume
            - --progress
            - json
