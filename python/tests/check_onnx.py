"""`gaitlab export --format onnx` against gaitlab's own actions: runs the
model with onnxruntime on the observations the npz archive of the same job
recorded and prints the largest deviation from gaitlab's actions.

    python3 check_onnx.py POLICY.onnx POLICY.npz
"""
import json
import sys

import numpy as np
import onnxruntime

model, archive = sys.argv[1:3]
session = onnxruntime.InferenceSession(model, providers=["CPUExecutionProvider"])
z = np.load(archive)
actions = session.run(["action"], {"obs": z["check.obs"].astype(np.float32)})[0]
print(json.dumps({"steps": len(actions), "onnxruntime": onnxruntime.__version__,
                  "max_action_deviation": float(np.abs(actions - z["check.action"]).max())}))
