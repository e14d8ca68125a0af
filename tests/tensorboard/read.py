"""Reads a job's event file with TensorBoard's own reader (EventAccumulator)
and prints every scalar as JSON: {tag: [[step, value], ...]}. The Rust test
(tests/experiment.rs) compares it with what gaitlab wrote."""
import json
import sys

from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

acc = EventAccumulator(sys.argv[1], size_guidance={"scalars": 0})
acc.Reload()
print(json.dumps({tag: [[e.step, e.value] for e in acc.Scalars(tag)]
                  for tag in acc.Tags()["scalars"]}))
