# The transform between two coordinate frames.
Vector3 translation
Quaternion rotation
