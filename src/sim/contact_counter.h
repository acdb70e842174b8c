// Contacts of the car with obstacles, checked at every physics step and read at a slower rate
// (the scorer's 50 Hz): a contact shorter than the reader's period is still seen, and two
// separate contacts within one period count twice.
#pragma once

#include <algorithm>

namespace carbench::sim {

class ContactCounter {
 public:
  struct Summary {
    int peak = 0;    // the most contacts at any step since the previous take()
    int starts = 0;  // periods of contact that began since the previous take()
  };
  // The number of obstacle contacts at one physics step.
  void record(int contacts) {
    if (contacts > 0 && now_ == 0) ++since_.starts;
    now_ = contacts;
    since_.peak = std::max(since_.peak, contacts);
  }
  // What happened since the previous take(); a contact still going on carries into the next.
  Summary take() {
    const Summary s = since_;
    since_ = {now_, 0};
    return s;
  }

 private:
  int now_ = 0;
  Summary since_;
};

}  // namespace carbench::sim
