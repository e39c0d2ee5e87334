"""rent_or_buy: the cheap function until the rent is spent, then the fast one."""
import time

from ocplan.search.rent import rent_or_buy


class Recorder:
    def __init__(self, name, delay=0.0):
        self.name, self.delay, self.calls = name, delay, 0

    def __call__(self, x):
        self.calls += 1
        if self.delay:
            time.sleep(self.delay)
        return (self.name, x)


def test_buy_at_once_returns_the_fast_function_itself():
    fast = Recorder("fast")
    assert rent_or_buy(lambda: Recorder("cheap"), lambda: fast, rent=1.0, compile_after=0) is fast


def test_buy_after_a_number_of_calls():
    cheap, fast = Recorder("cheap"), Recorder("fast")
    bought = []
    f = rent_or_buy(lambda: cheap, lambda: bought.append(1) or fast, rent=1e9, compile_after=3)
    assert [f(i)[0] for i in range(6)] == ["cheap"] * 3 + ["fast"] * 3
    assert bought == [1]


def test_rent_spent_then_fast():
    cheap, fast = Recorder("cheap"), Recorder("fast")
    f = rent_or_buy(lambda: cheap, lambda: fast, rent=0.0)
    assert [f(i) for i in range(3)] == [("cheap", 0), ("fast", 1), ("fast", 2)]


def test_rent_never_spent_never_buys():
    def buy():
        raise AssertionError("bought")

    f = rent_or_buy(lambda: Recorder("cheap"), buy, rent=float("inf"))
    assert all(f(i) == ("cheap", i) for i in range(100))


def test_calibration_keeps_the_faster():
    # The fast function really is faster: kept after the calibration calls.
    cheap, fast = Recorder("cheap", delay=0.002), Recorder("fast")
    f = rent_or_buy(lambda: cheap, lambda: fast, rent=0.0, calibrate=3)
    answers = [f(i)[0] for i in range(7)]
    assert answers == ["cheap"] * 4 + ["fast"] * 3  # rent call + 3 calibrating, both run
    assert fast.calls == 3 + 3
    # The "fast" one is slower after all: back to the cheap one for good.
    cheap, slow = Recorder("cheap"), Recorder("slow", delay=0.002)
    f = rent_or_buy(lambda: cheap, lambda: slow, rent=0.0, calibrate=3)
    assert [f(i)[0] for i in range(7)] == ["cheap"] * 7
    assert slow.calls == 3
