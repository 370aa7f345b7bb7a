format: tryon-batch-manifest
version: 1e400
