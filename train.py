"""python train.py robot=anymal terrain=rough  (see README; configs in conf/, main in cart/train.py)."""

from cart.train import main

if __name__ == "__main__":
    main()
