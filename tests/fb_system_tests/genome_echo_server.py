"""A minimal LoadGenome server for the workspace test: answers with the genome's length and sum."""

import math

from rclpy.node import Node

from fb_msgs.srv import LoadGenome
from fb_system_tests.ros_client import serve


class GenomeEchoServer(Node):
    def __init__(self) -> None:
        super().__init__("genome_echo_server")
        self.create_service(LoadGenome, "load_genome", self.on_load_genome)

    def on_load_genome(self, request: LoadGenome.Request, response: LoadGenome.Response):
        genes = list(request.genome.genes)
        response.success = len(genes) > 0 and all(math.isfinite(g) for g in genes)
        response.message = f"length={len(genes)} sum={sum(genes):.6f}"
        return response


def main() -> None:
    serve(GenomeEchoServer)


if __name__ == "__main__":
    main()
