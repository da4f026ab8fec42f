"""python train.py robot=anymal terrain=rough  (see README; configs in conf/, main in cart/train.py)."""

from cart.cli import run_cli
from cart.train import main

if __name__ == "__main__":
    run_cli(main)
