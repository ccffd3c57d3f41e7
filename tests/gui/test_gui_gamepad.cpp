// Gamepad driving end to end under Xvfb: an SDL virtual game controller is
// plugged in, drives the simulated robot (over the GUI's default loopback
// ARCOS link) through the main window's operator-command path, and the robot
// must stop when the deadman is released and when the pad is unplugged.
// Also: the e-stop button, the deadman re-arm, the on-screen joystick and the
// saved mapping.
#include <SDL.h>

#include <QDockWidget>
#include <QElapsedTimer>
#include <QFile>
#include <QLabel>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <atomic>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "sightline/sim/simulation.hpp"
#include "sightline/widgets/gamepad_input.hpp"
#include "sightline/widgets/gamepad_panel.hpp"
#include "sightline/widgets/joystick_widget.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/screenshot.hpp"
#include "sightline/widgets/session.hpp"

using namespace sightline;
using namespace sightline::gui;

namespace {
// A virtual controller in SDL's game-controller layout (6 axes, 15 buttons).
class VirtualPad {
 public:
  VirtualPad() {
    index_ = SDL_JoystickAttachVirtual(SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX,
                                       SDL_CONTROLLER_BUTTON_MAX, 0);
    if (index_ >= 0) js_ = SDL_JoystickOpen(index_);
  }
  ~VirtualPad() { unplug(); }
  bool ok() const { return js_ != nullptr; }
  void axis(int a, double v) { SDL_JoystickSetVirtualAxis(js_, a, static_cast<Sint16>(v * 32767)); }
  void button(int b, bool down) { SDL_JoystickSetVirtualButton(js_, b, down ? 1 : 0); }
  void unplug() {
    if (!js_) return;
    const int instance = SDL_JoystickInstanceID(js_);
    SDL_JoystickClose(js_);
    js_ = nullptr;
    for (int i = 0; i < SDL_NumJoysticks(); ++i)
      if (SDL_JoystickGetDeviceInstanceID(i) == instance) SDL_JoystickDetachVirtual(i);
  }

 private:
  int index_ = -1;
  SDL_Joystick *js_ = nullptr;
};

struct StopTimes {
  double command_ms = -1;  // the control loop's sent command became zero
  double braking_ms = -1;  // the simulated robot's measured speed began to fall
                           // (3 cm/s below its start)
  double robot_ms = -1;    // the simulated robot's measured speed fell below 1 cm/s
};
}  // namespace

class GamepadTest : public QObject {
  Q_OBJECT
  std::unique_ptr<Session> session_;
  std::unique_ptr<MainWindow> window_;

  GamepadInput *input() const { return window_->gamepadPanel()->input(); }
  sim::Simulation *sim() const { return session_->simulation(); }

  // Hold the deadman with the stick forward (or back, dir = -1) until the robot
  // is moving.
  bool driveForward(VirtualPad &pad, double dir = 1.0) {
    const GamepadMapping m = window_->gamepadPanel()->mapping();
    pad.axis(m.forwardAxis, -dir);  // SDL: stick up is negative
    pad.button(m.deadmanButton, true);
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < 5000) {
      QTest::qWait(10);
      if (dir * sim()->odometry().twist.v_mps > 0.8 * m.maxV_mps) return true;
    }
    return false;
  }
  // Does `action`, then times (on a thread of its own, so a busy GUI thread
  // cannot blur the figures) until the sent command and the robot's speed are
  // zero.
  StopTimes measureStop(const std::function<void()> &action, int timeout_ms = 3000) {
    StopTimes out;
    const double v0 = std::abs(sim()->odometry().twist.v_mps);
    std::atomic<bool> started{false}, done{false};
    std::thread sampler([&] {
      while (!started) std::this_thread::yield();
      QElapsedTimer t;
      t.start();
      while (t.elapsed() < timeout_ms && (out.command_ms < 0 || out.robot_ms < 0)) {
        const double ms = t.nsecsElapsed() / 1e6;
        if (out.command_ms < 0 && session_->control().lastOutput().command == Twist{}) out.command_ms = ms;
        const double v = std::abs(sim()->odometry().twist.v_mps);
        if (out.braking_ms < 0 && v < v0 - 0.03) out.braking_ms = ms;
        if (out.robot_ms < 0 && v < 0.01) out.robot_ms = ms;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      done = true;
    });
    started = true;
    action();
    while (!done) QTest::qWait(20);  // the GUI keeps running meanwhile, as it would for a user
    sampler.join();
    return out;
  }
  // Braking from `v` at the robot's deceleration limit is physics, not latency.
  double brakingTime_ms(double v) const { return 1000.0 * std::abs(v) / sim()->scenario().robot.maxAcc_mps2; }

 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);  // the mapping file goes to a test folder
    QFile::remove(GamepadPanel::defaultConfigPath());
    std::string err;
    session_ = Session::create(SessionOptions{}, err);
    QVERIFY2(session_, err.c_str());
    window_ = std::make_unique<MainWindow>(*session_);
    window_->show();
    QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
    session_->start();
    QVERIFY2(input()->available(), qPrintable(input()->error()));
    QTRY_VERIFY_WITH_TIMEOUT(session_->link() && session_->link()->status().state == LinkState::Connected, 20000);
  }
  void cleanupTestCase() {
    window_.reset();
    session_.reset();
  }

  void plugIn_isDetectedAsAGameController() {
    QVERIFY(!input()->connected());
    // Emitted on the poll thread: recorded through a queued connection, on this thread.
    QStringList changed;
    auto conn = connect(input(), &GamepadInput::deviceChanged, this, [&changed](const QString& n) { changed << n; },
                        Qt::QueuedConnection);
    VirtualPad pad;
    QVERIFY2(pad.ok(), SDL_GetError());
    QTRY_VERIFY_WITH_TIMEOUT(input()->connected(), 2000);
    QVERIFY(input()->isGameController());
    QTRY_VERIFY_WITH_TIMEOUT(changed.size() >= 1 && !changed.last().isEmpty(), 1000);
    QTRY_VERIFY_WITH_TIMEOUT(window_->gamepadPanel()->statusText().contains(input()->deviceName()), 1000);  // queued
    pad.unplug();
    QTRY_VERIFY_WITH_TIMEOUT(!input()->connected(), 2000);
    QTRY_VERIFY_WITH_TIMEOUT(changed.size() >= 2 && changed.last().isEmpty(), 1000);
    disconnect(conn);
  }

  // The display tick is the GUI thread's own (a timer), not an event the poll
  // thread posts 20 times a second: even a direct connection runs here.
  void polled_isEmittedOnTheGuiThread() {
    VirtualPad pad;
    QTRY_VERIFY_WITH_TIMEOUT(input()->connected(), 2000);
    std::atomic<int> onGui{0}, elsewhere{0};
    QThread* const gui = QThread::currentThread();
    auto conn = connect(
        input(), &GamepadInput::polled, this,
        [&, gui] { ++(QThread::currentThread() == gui ? onGui : elsewhere); }, Qt::DirectConnection);
    QTRY_VERIFY_WITH_TIMEOUT(onGui.load() >= 3, 2000);
    disconnect(conn);
    QCOMPARE(elsewhere.load(), 0);
  }

  void stickWithoutDeadman_doesNotDrive() {
    VirtualPad pad;
    QTRY_VERIFY_WITH_TIMEOUT(input()->connected(), 2000);
    std::atomic<int> cmds{0};  // the pad emits on its poll thread
    auto conn = connect(window_->gamepadPanel(), &GamepadPanel::operatorCommand, this, [&cmds] { ++cmds; },
                        Qt::DirectConnection);
    pad.axis(window_->gamepadPanel()->mapping().forwardAxis, -1.0);
    QTest::qWait(300);
    disconnect(conn);
    QCOMPARE(cmds.load(), 0);
    QVERIFY(std::abs(sim()->odometry().twist.v_mps) < 0.01);
  }

  void deadmanRelease_stopsTheRobotWithin300ms() {
    VirtualPad pad;
    QTRY_VERIFY_WITH_TIMEOUT(input()->connected(), 2000);
    QVERIFY2(driveForward(pad), qPrintable(QString("robot did not move: %1 m/s, arbiter '%2'")
                                               .arg(sim()->odometry().twist.v_mps)
                                               .arg(QString::fromStdString(session_->control().lastOutput().reason))));
    const double v0 = sim()->odometry().twist.v_mps;
    // SIGHTLINE_FIGURE_DIR=DIR keeps a README figure of the panel while the pad drives.
    if (const QString keep = qEnvironmentVariable("SIGHTLINE_FIGURE_DIR"); !keep.isEmpty()) {
      window_->findChild<QDockWidget *>("gamepadDock")->raise();
      QTest::qWait(300);
      QCOMPARE(saveWidgetPng(window_->gamepadPanel(), QDir(keep).filePath("gamepad-panel.png")), QString());
    }
    const int deadman = window_->gamepadPanel()->mapping().deadmanButton;
    const StopTimes s = measureStop([&] { pad.button(deadman, false); });  // the stick stays pushed
    std::printf(
        "deadman release at %.2f m/s: command zero after %.0f ms, "
        "robot braking after %.0f ms, "
        "below 1 cm/s after %.0f ms (braking at the robot's limit "
        "alone takes %.0f ms)\n",
        v0, s.command_ms, s.braking_ms, s.robot_ms, brakingTime_ms(v0));
    QVERIFY2(s.command_ms >= 0 && s.command_ms <= 300,
             qPrintable(QString("command zero after %1 ms").arg(s.command_ms)));
    QVERIFY2(s.braking_ms >= 0 && s.braking_ms <= 300,
             qPrintable(QString("robot braking after %1 ms").arg(s.braking_ms)));
    QVERIFY2(s.robot_ms >= 0 && s.robot_ms <= 300 + brakingTime_ms(v0),
             qPrintable(QString("robot stopped after %1 ms").arg(s.robot_ms)));
    // It stays stopped with the stick still pushed.
    QTest::qWait(300);
    QVERIFY(std::abs(sim()->odometry().twist.v_mps) < 0.01);
  }

  void unplugWhileDriving_stopsTheRobotWithin300ms() {
    VirtualPad pad;
    QTRY_VERIFY_WITH_TIMEOUT(input()->connected(), 2000);
    QVERIFY(driveForward(pad, -1.0));  // backwards: the tests don't run into the scenery
    const double v0 = sim()->odometry().twist.v_mps;
    const StopTimes s = measureStop([&] { pad.unplug(); });
    std::printf(
        "unplug at %.2f m/s: command zero after %.0f ms, robot braking "
        "after %.0f ms, "
        "below 1 cm/s after %.0f ms (braking alone %.0f ms)\n",
        v0, s.command_ms, s.braking_ms, s.robot_ms, brakingTime_ms(v0));
    QVERIFY(!input()->connected());
    QVERIFY2(s.command_ms >= 0 && s.command_ms <= 300,
             qPrintable(QString("command zero after %1 ms").arg(s.command_ms)));
    QVERIFY2(s.braking_ms >= 0 && s.braking_ms <= 300,
             qPrintable(QString("robot braking after %1 ms").arg(s.braking_ms)));
    QVERIFY2(s.robot_ms >= 0 && s.robot_ms <= 300 + brakingTime_ms(v0),
             qPrintable(QString("robot stopped after %1 ms").arg(s.robot_ms)));
  }

  void estopButton_engagesAndTheDeadmanMustBeLetGoAfterRelease() {
    VirtualPad pad;
    QTRY_VERIFY_WITH_TIMEOUT(input()->connected(), 2000);
    const GamepadMapping m = window_->gamepadPanel()->mapping();
    QVERIFY(driveForward(pad));
    pad.button(m.estopButton, true);
    QTRY_VERIFY_WITH_TIMEOUT(session_->control().estopped(), 500);
    pad.button(m.estopButton, false);
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(sim()->odometry().twist.v_mps) < 0.01, 2000);
    window_->toggleEstop();  // released at the bench, deadman and stick still held
    QVERIFY(!session_->control().estopped());
    QTest::qWait(400);
    QVERIFY2(std::abs(sim()->odometry().twist.v_mps) < 0.01,
             "drove off after the e-stop release with the deadman held");
    QVERIFY(input()->awaitingDeadmanRelease());
    pad.button(m.deadmanButton, false);
    QTest::qWait(50);
    QVERIFY(driveForward(pad));  // pressed again: live
    pad.button(m.deadmanButton, false);
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(sim()->odometry().twist.v_mps) < 0.01, 2000);
  }

  void onScreenJoystick_dragDrivesAndReleaseStops() {
    JoystickWidget *js = window_->gamepadPanel()->joystick();
    window_->findChild<QDockWidget *>("gamepadDock")->raise();
    QTRY_VERIFY_WITH_TIMEOUT(js->isVisible() && js->width() > 50, 2000);
    QSignalSpy cmds(window_->gamepadPanel(), &GamepadPanel::operatorCommand);
    const QPoint c = js->rect().center();
    QTest::mousePress(js, Qt::LeftButton, {}, c);
    // A drag with the button held (QTest::mouseMove carries no buttons for
    // widgets).
    const QPoint up = c - QPoint(0, js->height() / 2 - 8);
    QMouseEvent drag(QEvent::MouseMove, up, js->mapToGlobal(up), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(js, &drag);
    QVERIFY(js->dragging());
    QTRY_VERIFY_WITH_TIMEOUT(sim()->odometry().twist.v_mps > 0.1, 3000);
    QVERIFY(!cmds.isEmpty() && cmds.last().at(0).value<Twist>().v_mps > 0.1);
    QTest::mouseRelease(js, Qt::LeftButton, {}, c);
    QCOMPARE(cmds.last().at(0).value<Twist>(), Twist{});
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(sim()->odometry().twist.v_mps) < 0.01, 2000);
  }

  void mappingEdit_appliesAndIsSaved_badEditIsRefused() {
    GamepadPanel *p = window_->gamepadPanel();
    GamepadMapping m = p->mapping();
    m.maxV_mps = 0.2;
    m.deadmanButton = 10;
    QCOMPARE(p->setMapping(m), QString());
    QCOMPARE(p->input()->mapping(), m);
    QFile f(p->configPath());
    QVERIFY(f.open(QIODevice::ReadOnly));
    GamepadMapping back;
    QCOMPARE(fromJson(nlohmann::json::parse(f.readAll().toStdString()), back), std::string());
    QCOMPARE(back, m);
    // A panel created later reads it.
    GamepadPanel again(nullptr, p->configPath());
    QCOMPARE(again.mapping(), m);
    GamepadMapping bad = m;
    bad.estopButton = bad.deadmanButton;
    QVERIFY(p->setMapping(bad).contains("estopButton"));
    QCOMPARE(p->mapping(), m);
    // A corrupt file is reported and the defaults are used.
    QTemporaryDir dir;
    const QString path = dir.filePath("gamepad.json");
    QFile c(path);
    QVERIFY(c.open(QIODevice::WriteOnly));
    c.write("{\"deadzone\": 7}");
    c.close();
    GamepadPanel corrupt(nullptr, path);
    QCOMPARE(corrupt.mapping(), GamepadMapping{});
    QVERIFY(corrupt.findChild<QLabel *>("gamepad.message")->text().contains("deadzone"));
    QCOMPARE(p->setMapping(GamepadMapping{}), QString());
  }
};

QTEST_MAIN(GamepadTest)
#include "test_gui_gamepad.moc"
