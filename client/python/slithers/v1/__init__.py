"""Generated stubs of proto/slithers/v1/planner.proto (``planner_pb2``, ``planner_pb2_grpc``).

Made by client/python/tools/generate_stubs.py with the system protoc and grpc_python_plugin; do
not edit them by hand.
"""
