#pragma once
// The robot connection panel (issue 3): protocol, transport, serial port list
// with refresh, baud, host:port; connect/disconnect; link state, age of the
// last packet, battery, bumpers, stall, motors. The panel only describes what
// the user asks for (ConnectionRequest) and shows a RobotStatus: opening links
// is the link layer's job (core/robot), wired by whoever owns the session.
#include <functional>
#include <vector>

#include <QString>
#include <QWidget>

#include "sightline/robot/robot_link.hpp"

class QComboBox;
class QSpinBox;
class QLineEdit;
class QPushButton;
class QLabel;
class QFormLayout;

namespace sightline::gui {

struct ConnectionRequest {
  QString protocol = "simulator";  // "simulator" (in-process), "arcos", "line", "rosbridge"
  QString transport = "direct";    // "direct", "serial", "tcp", "udp", "ws"
  QString serialPort;              // e.g. "/dev/ttyUSB0"
  int baud = 115200;
  QString host = "127.0.0.1";
  int port = 8101;
  // The link URI of issue 3 ("serial:/dev/ttyUSB0?baud=38400", "tcp://127.0.0.1:8101", ...);
  // "sim:direct" for the in-process simulator.
  QString uri() const;
  bool operator==(const ConnectionRequest&) const = default;
};

struct SerialPortEntry {
  QString name, description, usbId;  // usbId "VID:PID" or empty
};

class ConnectionPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ConnectionPanel(QWidget* parent = nullptr);
  // Supplies the serial port list on refresh (the link layer's port enumeration).
  void setPortLister(std::function<std::vector<SerialPortEntry>()> lister);
  ConnectionRequest request() const;
  void setRequest(const ConnectionRequest& r);
  RobotStatus shownStatus() const { return status_; }

 public slots:
  // `link`: what the session actually drives ("arcos tcp://127.0.0.1:PORT" for
  // the built-in simulator over loopback), shown beside the state.
  void showStatus(const sightline::RobotStatus& s, const QString& link = {});
  void refreshPorts();

 signals:
  void connectRequested(const sightline::gui::ConnectionRequest& r);
  void disconnectRequested();

 private:
  QFormLayout* buildStatusForm();
  void updateEnabled();
  QComboBox *protocol_, *transport_, *ports_;
  QSpinBox *baud_, *tcpPort_;
  QLineEdit* host_;
  QPushButton *refresh_, *connect_, *disconnect_;
  QLabel *state_, *link_, *age_, *battery_, *flags_, *error_;
  std::function<std::vector<SerialPortEntry>()> lister_;
  RobotStatus status_;
};

}  // namespace sightline::gui

Q_DECLARE_METATYPE(sightline::gui::ConnectionRequest)
